// `gazedrop sim`: makes a dataset of simulated drives (driver-view frames, expert steering, overtake
// button, recovery flags, 60 Hz gaze) and its dataset.json. See docs/simulator.md.
#include <chrono>
#include <iostream>

#include "app/command_table.hpp"
#include "core/sim/sim_drive.hpp"
#include "core/util/format.hpp"

namespace gd::app {

namespace {

struct SimOptions {
  std::string out;
  std::vector<std::string> tracks = {"T1", "T2", "T3", "T4", "T5"};
  int trials = 1;
  double seconds = 0;
  std::uint64_t seed = 0;
  double fps = 20;
  std::string traffic = "light";
  double recovery = 0;
  int width = 320, height = 160;
  bool force = false, json = false;
};

// The arguments that decide the content, as a command that regenerates it (the output folder and
// --force are left out, so that the same data made in two places is byte-identical).
std::string source_of(const SimOptions& o) {
  std::string tracks;
  for (const auto& t : o.tracks) tracks += (tracks.empty() ? "" : ",") + t;
  return "gazedrop sim --tracks " + tracks + " --trials " + std::to_string(o.trials) + " --seconds " +
         shortest(o.seconds) + " --seed " + std::to_string(o.seed) + " --fps " + shortest(o.fps) + " --traffic " +
         o.traffic + " --recovery " + shortest(o.recovery) + " --width " + std::to_string(o.width) + " --height " +
         std::to_string(o.height);
}

int run_sim(const SimOptions& o) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  sim::DatasetSpec spec;
  spec.out = o.out;
  spec.tracks = o.tracks;
  spec.trials = o.trials;
  spec.force = o.force;
  spec.source = source_of(o);
  spec.drive.seconds = o.seconds;
  spec.drive.seed = o.seed;
  spec.drive.fps = o.fps;
  spec.drive.recovery = o.recovery;
  spec.drive.width = o.width;
  spec.drive.height = o.height;
  auto traffic = sim::traffic_density_from_string(o.traffic);
  if (!traffic) throw InputError("", 0, "--traffic", "expected none, light or dense, found '" + o.traffic + "'");
  spec.drive.traffic = *traffic;

  const long per_drive = std::max(1L, std::lround(o.seconds * o.fps));
  const long total = per_drive * static_cast<long>(o.tracks.size()) * o.trials;
  long drives_done = 0;
  std::string current;
  Progress progress("sim", total);
  auto drives = sim::generate_dataset(spec, [&](const std::string& name, long done, long) {
    if (name != current) {
      if (!current.empty()) ++drives_done;
      current = name;
    }
    progress.update(drives_done * per_drive + done, name);
  });
  progress.finish();
  const double elapsed = std::chrono::duration<double>(clock::now() - start).count();
  long frames = 0;
  for (const auto& d : drives) frames += d.frames;
  if (o.json) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const auto& d : drives)
      a.push_back({{"name", d.name},
                   {"track", d.track},
                   {"frames", d.frames},
                   {"overtakes", d.overtakes},
                   {"overtake_frames", d.overtake_frames},
                   {"recovery_frames", d.recovery_frames},
                   {"steering_min", d.steering_min},
                   {"steering_max", d.steering_max},
                   {"gaze_samples", d.gaze_samples},
                   {"gaze_valid", d.gaze_valid}});
    nlohmann::ordered_json j = {
        {"out", o.out}, {"source", spec.source}, {"drives", a}, {"frames", frames}, {"elapsed_s", elapsed}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "drive   frames  overtakes (frames)  recovery  steering deg     gaze valid\n";
    for (const auto& d : drives) {
      char line[160];
      std::snprintf(
          line, sizeof line, "%-7s %6ld  %9d (%6ld)  %8ld  %+6.2f .. %+5.2f  %5.1f%%\n", d.name.c_str(), d.frames,
          d.overtakes, d.overtake_frames, d.recovery_frames, d.steering_min, d.steering_max,
          d.gaze_samples ? 100.0 * static_cast<double>(d.gaze_valid) / static_cast<double>(d.gaze_samples) : 0.0);
      std::cout << line;
    }
    std::cout << "wrote " << drives.size() << " drives (" << frames << " frames) and dataset.json to " << o.out << "\n";
  }
  std::cerr << "sim: " << frames << " frames in " << fixed(elapsed, 1) << " s\n";
  return exit_ok;
}

}  // namespace

void add_sim_command(CLI::App& app, CommandTable& table) {
  auto o = std::make_shared<SimOptions>();
  CLI::App* sub =
      app.add_subcommand("sim", "Make a dataset of simulated highway drives with an expert driver and 60 Hz gaze");
  sub->add_option("--out", o->out, "Output folder (new or empty; see --force)")->required();
  sub->add_option("--tracks", o->tracks, "Tracks, comma-separated: T1,T2 seen; T3,T4,T5 unseen (default all)")
      ->delimiter(',');
  sub->add_option("--trials", o->trials, "Drives per track (folders <track>_01, _02, ...)")->capture_default_str();
  sub->add_option("--seconds", o->seconds, "Length of each drive, s")->required();
  sub->add_option("--seed", o->seed, "Seed of the traffic, driver and gaze randomness (tracks are fixed)")
      ->required()
      ->check(kNotNegative);
  sub->add_option("--fps", o->fps, "Frames per second; must divide 600")->capture_default_str();
  sub->add_option("--traffic", o->traffic, "Traffic density: none, light or dense")->capture_default_str();
  sub->add_option("--recovery", o->recovery, "Fraction of frames in recovery-from-drift episodes (flagged)")
      ->capture_default_str();
  sub->add_option("--width", o->width, "Frame width, px")->capture_default_str();
  sub->add_option("--height", o->height, "Frame height, px")->capture_default_str();
  sub->add_flag("--force", o->force, "Write into a non-empty folder, replacing drives of the same names");
  sub->add_flag("--json", o->json, "Print the summary as JSON");
  sub->footer(
      "The same arguments give byte-identical output. Exit status: 0 = ok, 1 = refused or failed, 2 = usage error.");
  table.add(sub, [o] { return guarded([&] { return run_sim(*o); }); });
}

}  // namespace gd::app
