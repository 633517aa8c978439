// `gazedrop align DRIVE --gaze FILE --format F [--lead S] [--max-offset S] [--frame-size WxH] [--json]`:
// estimates the offset between a gaze file's clock and the drive's from the steering and the
// horizontal gaze (core/import/gaze_align.hpp), for `import gaze --offset`. Read-only.
#include <iostream>

#include "app/command_table.hpp"
#include "core/import/gaze_align.hpp"
#include "core/util/format.hpp"

namespace gd::app {

namespace {

struct AlignArgs {
  std::string drive, gaze, format, frame_size;
  AlignOptions o;
  bool json = false;
};

int run_align(const AlignArgs& a) {
  Problems problems;
  const Drive drive = Drive::open(a.drive, problems);
  GazeReadOptions ro;
  if (!a.frame_size.empty()) ro.frame_size = parse_frame_size(a.frame_size);
  ImportReport report;
  const RawGaze gaze = read_gaze_file(*parse_gaze_format(a.format), a.gaze, ro, report);
  const AlignResult r = estimate_gaze_offset(drive, gaze, a.o);
  const std::string suggestion = "gazedrop import gaze --format " + a.format + " " + a.gaze + " --drive " + a.drive +
                                 " --offset " + fixed(r.offset_s, 2);
  if (a.json) {
    nlohmann::json j = {{"ok", true},
                        {"offset_s", r.offset_s},
                        {"correlation", r.correlation},
                        {"runner_up", {{"offset_s", r.runner_up_offset_s}, {"correlation", r.runner_up}}},
                        {"points", r.points},
                        {"overlap_s", r.overlap_s},
                        {"peak_width_s", r.lobe_s},
                        {"lead_s", a.o.lead_s},
                        {"confidence", r.confidence()},
                        {"import", suggestion}};
    std::cout << j.dump(2) << "\n";
    return exit_ok;
  }
  std::cout << "offset     " << fixed(r.offset_s, 2) << " s: drive t = (gaze t - first gaze t) + "
            << fixed(r.offset_s, 2) << "\n"
            << "evidence   steering vs horizontal gaze " << shortest(a.o.lead_s)
            << " s earlier: r = " << fixed(r.correlation, 3) << " over " << fixed(r.overlap_s, 1)
            << " s of the drive, the peak " << fixed(r.lobe_s, 2) << " s wide (within 0.1 of r); "
            << (r.runner_up > -1
                    ? "the next peak: r = " + fixed(r.runner_up, 3) + " at " + fixed(r.runner_up_offset_s, 2) + " s"
                    : std::string("no other peak"))
            << "\n"
            << "confidence " << r.confidence()
            << (std::string(r.confidence()) == "high"
                    ? ""
                    : " (a weak, broad or ambiguous peak, or under 30 s of overlap: check that the drive has bends and "
                      "the gaze covers it; --lead sets the look-ahead)")
            << "\n"
            << "import     " << suggestion << "\n";
  return exit_ok;
}

}  // namespace

void add_align_command(CLI::App& app, CommandTable& table) {
  auto a = std::make_shared<AlignArgs>();
  CLI::App* sub = app.add_subcommand(
      "align", "Estimate the offset between a gaze file's clock and a drive's from the steering (read-only)");
  sub->add_option("DRIVE", a->drive, "The drive folder")->required();
  sub->add_option("--gaze", a->gaze, "The eye tracker's export")->required()->check(CLI::ExistingFile);
  sub->add_option("--format", a->format, "pupil, tobii, tobii-tsv, dreyeve, datad (as import gaze)")
      ->check(CLI::IsMember({"pupil", "tobii", "tobii-tsv", "dreyeve", "datad"}))
      ->required();
  sub->add_option("--frame-size", a->frame_size, "WxH, as import gaze takes it (dreyeve, tobii-tsv, datad)");
  sub->add_option("--lead", a->o.lead_s, "Seconds the gaze leads the steering (default 1)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  sub->add_option("--max-offset", a->o.max_offset_s, "Offsets searched: -S .. +S seconds (default 60)")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  sub->add_flag("--json", a->json, "Print the estimate as JSON");
  sub->footer(
      "Drivers look into a bend about 1 s before they steer into it: the offset at which the horizontal gaze,\n"
      "that much earlier, correlates best with the steering is the clocks' offset. Use it with\n"
      "`gazedrop import gaze ... --offset S`. Exit status: 0 = estimated, 1 = refused, 2 = usage error.");
  table.add(sub, [a] { return guarded([&] { return run_align(*a); }, a->json); });
}

}  // namespace gd::app
