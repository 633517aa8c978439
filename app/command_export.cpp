// `gazedrop export DRIVE [--frames A-B | --segments overtake] [--what overlay,timeline,video,csv,frames]
// [--model M] [--compare MODEL_B] [--gaze-model G] [--scale S] --out DIR [--force]`: PNG overlays, timeline plots, MJPG
// videos and CSV tables of a drive, as a reviewer puts them in a report. Never writes into the drive.
#include <iostream>
#include <sstream>

#include "app/command_table.hpp"
#include "app/interrupt.hpp"
#include "core/drive/dataset.hpp"
#include "core/export/export_job.hpp"
#include "core/gaze/estimated_gaze.hpp"
#include "core/infer/drive_predictions.hpp"
#include "core/input/gaze_provider.hpp"
#include "core/labels/label_store.hpp"
#include "core/util/csv.hpp"

namespace gd::app {

namespace fs = std::filesystem;

namespace {

struct ExportArgs {
  std::string drive, frames, segments, what, model, compare, gaze_model, out;
  int scale = 3, mc = 50;
  bool force = false, no_model = false, json = false;
};

std::optional<FrameRange> parse_range_syntax(const std::string& s) {
  auto dash = s.find('-');
  auto a = parse_int(s.substr(0, dash)), b = dash == std::string::npos ? a : parse_int(s.substr(dash + 1));
  if (!a || !b || *a < 0 || *b < *a) return std::nullopt;
  return FrameRange{static_cast<long>(*a), static_cast<long>(*b)};
}

// A malformed range is a usage error (exit 2, checked by CLI11); a range past the drive's end is not.
const CLI::Validator frame_range_syntax(
    [](std::string& s) {
      return parse_range_syntax(s) ? std::string()
                                   : "expected A-B with 0 <= A <= B (inclusive, 0-based), found '" + s + "'";
    },
    "A-B");

FrameRange parse_range(const std::string& s, long n) {
  auto r = parse_range_syntax(s);
  if (!r) throw InputError("", 0, "--frames", "expected A-B with 0 <= A <= B (inclusive, 0-based), found '" + s + "'");
  if (r->last >= n)
    throw InputError("", 0, "--frames", "expected frames within 0-" + std::to_string(n - 1) + ", found '" + s + "'");
  return *r;
}

int run_export_command(const ExportArgs& a) {
  Problems problems;
  Drive drive = Drive::open(a.drive, problems);
  LabelStore labels = LabelStore::open_read_only(drive, problems);
  std::optional<Dataset> ds;
  if (auto dir = dataset_of_drive(a.drive)) {
    Problems ignored;
    try {
      ds.emplace(Dataset::open(*dir, ignored));
    } catch (const InputError& e) {
      // Refused as info refuses it: the predictions would come from its model, so without
      // --model (or --no-model) this export cannot do its work.
      if (a.model.empty() && !a.no_model) throw;
      print_problems(e.problems());
    }
  }
  ExportPlan plan;
  plan.out = a.out;
  plan.scale = a.scale;
  plan.force = a.force;
  if (!a.frames.empty() && !a.segments.empty())
    throw InputError("", 0, "--frames", "give --frames or --segments, not both");
  if (!a.frames.empty()) {
    plan.ranges.push_back(parse_range(a.frames, drive.frame_count()));
  } else if (!a.segments.empty()) {
    auto kind = segment_kind_from_string(a.segments);
    if (!kind) throw InputError("", 0, "--segments", "expected overtake or exclude, found '" + a.segments + "'");
    for (const auto& s : labels.segments())
      if (s.kind == *kind) plan.ranges.push_back({s.start, s.end - 1});
    if (plan.ranges.empty()) throw InputError(a.drive, 0, "--segments", "the drive has no " + a.segments + " segments");
  } else {
    plan.ranges.push_back({0, drive.frame_count() - 1});
  }
  // Default: overlays and a timeline for a range; a timeline and the tables for a whole drive.
  std::string what = !a.what.empty()                            ? a.what
                     : (a.frames.empty() && a.segments.empty()) ? "timeline,csv"
                                                                : "overlay,timeline";
  std::stringstream ws(what);
  for (std::string w; std::getline(ws, w, ',');) {
    auto x = export_what_from_string(std::string(trim(w)));
    if (!x) throw InputError("", 0, "--what", "expected overlay, timeline, video, csv or frames, found '" + w + "'");
    if ((*x == ExportWhat::overlay || *x == ExportWhat::video || *x == ExportWhat::frames) && !drive.has_images())
      throw InputError(a.drive, 0, "--what", "this drive has no images: overlays, videos and frames need them");
    plan.what.insert(*x);
  }

  DriveExportContext ctx;
  ctx.drive = &drive;
  ctx.segments = labels.segments();
  std::optional<fs::path> model = !a.model.empty() ? std::optional<fs::path>(a.model)
                                  : ds             ? ds->model_path()
                                                   : std::nullopt;
  if (a.no_model) model.reset();
  if (!a.gaze_model.empty()) require_usable_gaze_model(a.gaze_model, "--gaze-model");
  const std::optional<fs::path> gaze_model =
      gaze_model_for(a.gaze_model.empty() ? std::nullopt : std::optional<fs::path>(a.gaze_model), ds ? &*ds : nullptr,
                     MissingGazeModel::kept);
  std::unique_ptr<EstimatedGazeSource> estimated = open_estimated_gaze(drive, gaze_model);
  ctx.estimated = estimated.get();
  ctx.predictions.assign(static_cast<std::size_t>(drive.frame_count()), FramePrediction{});
  std::vector<long> frames;
  for (const auto& r : plan.ranges)
    for (long f = r.first; f <= r.last; ++f) frames.push_back(f);
  // A model's predictions of the plan's frames (through the drive's prediction cache).
  auto predict = [&](const fs::path& m) {
    PredictionSettings ps;
    ps.mc_passes = a.mc;
    // The estimated variant drives with the same estimated maps the overlay shows.
    std::unique_ptr<Predictor> predictor = load_predictor(m, ps, &problems, estimated_map_fn(std::nullopt, gaze_model));
    std::string identity = model_identity(m);
    if (predictor->gaze_variant() == nn::DropoutVariant::estimated)
      identity += "+gaze-" + estimated_gaze_identity(drive, gaze_model);
    std::cerr << "gazedrop export: predicting " << frames.size() << " frames with " << m.filename().string()
              << " (MC T=" << a.mc << ")\n";
    return drive_predictions(drive, ctx.segments, *predictor, {identity, labels.hash()}, frames, false, problems);
  };
  if (!a.compare.empty() && !model)
    throw InputError("", 0, "--compare", "needs a model A to compare with: give --model (the dataset names none)");
  if (model) {
    ctx.model_name = model->filename().string();
    ctx.predictions = predict(*model);
  } else {
    std::cerr << "gazedrop export: no model ("
              << (a.no_model ? "--no-model" : "the dataset names none and --model is not given")
              << "): predictions are n/a\n";
  }
  if (!a.compare.empty()) {
    ctx.compare_name = fs::path(a.compare).filename().string();
    if (ctx.compare_name == ctx.model_name) ctx.compare_name = a.compare;  // two files of one name: tell them apart
    ctx.compare_predictions = predict(a.compare);
  }
  if (!problems.empty()) print_problems(problems);
  Progress progress("exporting", 1);
  InterruptGuard interrupt;  // Ctrl-C or SIGTERM: stop before the next frame, nothing half written
  ctx.cancel = &InterruptGuard::flag();
  std::vector<fs::path> files;
  try {
    files = run_export(ctx, plan, [&](long done, long total) {
      progress.set_total(total);
      progress.update(done);
    });
  } catch (const ExportCancelled&) {
    throw InputError("", 0, "", "interrupted: the files written before the signal stay; none is half written");
  }
  progress.finish();
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& f : files) j.push_back(f.string());
    std::cout << nlohmann::json{{"written", j}}.dump(2) << "\n";
  } else {
    for (const auto& f : files) std::cout << f.string() << "\n";
  }
  return exit_ok;
}

}  // namespace

void add_export_command(CLI::App& app, CommandTable& table) {
  auto a = std::make_shared<ExportArgs>();
  CLI::App* sub = app.add_subcommand(
      "export", "Export frame overlays, timeline plots, videos and CSV tables of a drive (read-only)");
  sub->add_option("DRIVE", a->drive, "A drive folder")->required();
  sub->add_option("--out", a->out, "The folder to write into")->required();
  sub->add_option("--frames", a->frames, "A frame range A-B, inclusive and 0-based (default: the whole drive)")
      ->check(frame_range_syntax);
  sub->add_option("--segments", a->segments, "Every segment of this kind (overtake or exclude) instead of --frames");
  sub->add_option("--what", a->what,
                  "Comma list of overlay, timeline, video, csv, frames (the drive's own images as PNG, in "
                  "<drive>_frames/) (default: overlay,timeline for a range; "
                  "timeline,csv for the whole drive)");
  sub->add_option("--model", a->model, "Driving model for the predictions (default: the dataset's model)");
  sub->add_flag("--no-model", a->no_model, "Export without predictions even when the dataset names a model");
  sub->add_option("--compare", a->compare,
                  "A second model (B) drawn beside the first (A): both predictions and MC bands, named in the legend")
      ->check(CLI::ExistingFile)
      ->excludes("--no-model");
  sub->add_option("--gaze-model", a->gaze_model, "Gaze model for estimated gaze (default: the dataset's)");
  sub->add_option("--scale", a->scale, "Overlay upscaling of the frame (default 3)")->check(CLI::Range(1, 8));
  sub->add_option("--mc", a->mc, "MC dropout passes for the uncertainty band (default 50; 0 = none)")
      ->check(CLI::Range(0, 1000));
  sub->add_flag("--force", a->force, "Replace files that exist");
  sub->add_flag("--json", a->json, "Print the written files as JSON");
  sub->footer(
      "Files: <drive>_f000010_overlay.png, <drive>_f000010-000012_timeline.png, <drive>_f000010-000012_overlay.avi,\n"
      "<drive>_frames.csv, <drive>_annotations.csv. Progress on stderr; the written files on stdout.");
  table.add(sub, [a] { return guarded([&] { return run_export_command(*a); }); });
}

}  // namespace gd::app
