// `gazedrop report [--dataset DIR | --sim] --out DIR [--quick|--full] [--seeds N]`: runs the paper's
// experiments (docs/report.md) and writes OUT/report.md with its charts; resumable.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/command_table.hpp"
#include "app/interrupt.hpp"
#include "app/report/report_runner.hpp"
#include "app/report/report_writer.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"

namespace gd::app {

namespace fs = std::filesystem;

namespace {

struct ReportArgs {
  std::string dataset, out, gaze_model;
  bool sim = false, quick = false, standard = false, full = false, force = false, json = false;
  int seeds = 0, threads = 2;
  std::string command_line;
};

// The source revision this binary was built from, as far as the checkout can tell, and the build.
std::string build_description() {
  std::string rev = "unknown revision";
  const std::string cmd = std::string("git -C '") + GAZEDROP_SOURCE_DIR + "' describe --always --dirty 2>/dev/null";
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[128] = {};
    if (std::fgets(buf, sizeof buf, p)) {
      rev = buf;
      while (!rev.empty() && (rev.back() == '\n' || rev.back() == '\r')) rev.pop_back();
    }
    ::pclose(p);
  }
#ifdef NDEBUG
  const char* type = "optimised (NDEBUG)";
#else
  const char* type = "with assertions";
#endif
  return "`" + rev + "`, g++ " + __VERSION__ + ", " + type;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return buf;
}

int run_report_command(const ReportArgs& a) {
  if (a.quick + a.standard + a.full > 1)
    throw InputError("", 0, "--quick/--standard/--full", "expected one of them, found several");
  if (!a.dataset.empty() && a.sim) throw InputError("", 0, "--dataset/--sim", "expected one of them, found both");
  ReportInputs in;
  in.plan = a.full ? full_plan() : a.standard ? standard_plan() : quick_plan();
  if (a.seeds > 0) in.plan.seeds = first_seeds(a.seeds);
  in.plan.threads = a.threads;
  in.out = a.out;
  if (!a.dataset.empty()) in.dataset = fs::path(a.dataset);
  if (!a.gaze_model.empty()) in.gaze_model = fs::path(a.gaze_model);
  in.command_line = a.command_line;
  in.force = a.force;
  const std::string build = build_description();
  std::error_code ec;
  if (in.dataset && !fs::exists(*in.dataset, ec))
    throw InputError(a.dataset, 0, "", "not found (expected a dataset folder)");
  fs::create_directories(in.out, ec);
  if (ec) throw IoError(in.out.string() + ": cannot create the folder: " + ec.message());

  InterruptGuard interrupt;
  const auto start = std::chrono::steady_clock::now();
  auto log = [&](const std::string& line) {
    if (Progress::quiet()) return;
    const double m = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 60;
    std::cerr << "report " << fixed(m, 1) << " min: " << line << "\n";
  };
  log(std::string("plan ") + in.plan.name + ": " + std::to_string(in.plan.runs().size()) + " driving models over " +
      std::to_string(in.plan.seeds.size()) + " seeds, into " + in.out.string());
  nlohmann::json results = run_report(in, log, &InterruptGuard::flag());
  const fs::path md = write_report(in.out, results, in.plan, {build, utc_now()});
  if (a.json) {
    std::cout << nlohmann::json{{"report", md.string()},
                                {"results", (in.out / "results.json").string()},
                                {"finished", results.value("finished", false)},
                                {"seconds", results.value("seconds", 0.0)}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << (results.value("finished", false) ? "wrote " : "wrote the unfinished ") << md.string() << " in "
              << fixed(results.value("seconds", 0.0) / 60, 1) << " min\n";
  }
  if (results.value("interrupted", false)) {
    std::cerr << "gazedrop report: interrupted; run the same command again to resume\n";
    return exit_failed;
  }
  return exit_ok;
}

}  // namespace

void add_report_command(CLI::App& app, CommandTable& table) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* sub =
      app.add_subcommand("report", "Run the paper's experiments and write OUT/report.md with charts (resumable)");
  sub->add_option("--out", a->out, "The report's folder (report.md, charts, results.json, models, the simulated data)")
      ->required();
  sub->add_option("--dataset", a->dataset, "Your dataset instead of the simulator's (no closed loop then)");
  sub->add_flag("--sim", a->sim, "Simulate the dataset (the default)");
  sub->add_flag("--quick", a->quick, "About 30 minutes on two cores: 6000 frames, 3 seeds, dp 0.1..0.7 (the default)");
  sub->add_flag(
      "--standard", a->standard,
      "About 90 minutes on two cores: networks that drive (12,000 training frames, one DAgger round), the methods of "
      "Table 2, 3 seeds, closed loop 2 km x 2 episodes per unseen track");
  sub->add_flag("--full", a->full, "Hours: 40,000 frames, 5 seeds, dp 0.1..0.8 in steps of 0.1");
  sub->add_option("--seeds", a->seeds,
                  "Seeds 1..N of the driving models (default 3 with --quick and --standard, 5 with --full)")
      ->check(CLI::Range(1, 50));
  sub->add_option("--gaze-model", a->gaze_model, "Use this gaze network instead of training one");
  sub->add_option("--threads", a->threads, "Threads (default 2)")->check(CLI::Range(1, 64));
  sub->add_flag("--force", a->force, "Start again when OUT holds a report made with other settings");
  sub->add_flag("--json", a->json, "Print where the report is as JSON");
  sub->footer("Progress goes to stderr; Ctrl-C stops after the current step, and the same command resumes.");
  table.add(sub, [a, sub] {
    a->command_line = command_line_of(*sub);
    return guarded([&] { return run_report_command(*a); });
  });
}

}  // namespace gd::app
