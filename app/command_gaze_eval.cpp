// `gazedrop gaze eval DATASET [--gaze-model M] [--size WxH] [--json]`: the paper's Table 1 (KL and CC
// against the real gaze map, per track and for the seen and unseen tracks) for the centre blob and the
// estimated maps (core/gaze/gaze_eval.hpp). Read-only: it never writes into the dataset.
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/command_gaze.hpp"
#include "app/command_table.hpp"
#include "core/drive/dataset.hpp"
#include "core/gaze/estimated_gaze.hpp"
#include "core/gaze/gaze_eval.hpp"
#include "core/util/format.hpp"

namespace gd::app {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {

struct EvalOptions {
  std::string path, gaze_model, size = "128x64";
  bool json = false;
};

ojson optional_number(const std::optional<double>& v) { return v ? ojson(*v) : ojson(nullptr); }

ojson mean_json(const MeanKlCc& m) {
  return {{"kl", optional_number(m.kl())},
          {"cc", optional_number(m.cc())},
          {"frames", m.frames},
          {"cc_undefined_frames", m.cc_undefined}};
}

ojson group_json(const GazeEvalGroup& g) {
  return {{"drives", g.drives},
          {"frames", g.frames},
          {"frames_with_gaze", g.frames_with_gaze},
          {"frames_without_gaze", g.frames_without_gaze},
          {"frames_unreadable", g.frames_unreadable},
          {"blob", mean_json(g.blob)},
          {"estimated", mean_json(g.estimated)}};
}

std::string cell(const std::optional<double>& v) { return v ? fixed(*v, 3) : "n/a"; }

// The table: one column group (KL, CC) per track, then the seen and unseen averages.
void print_table(const GazeEvalResult& r, const std::string& path, const FrameGazeStatsSettings& s) {
  struct Group {
    std::string title;
    const GazeEvalGroup* g;
  };
  std::vector<Group> groups;
  for (const auto& t : r.tracks) groups.push_back({t.name + " (" + to_string(t.split) + ")", &t.result});
  groups.push_back({"seen average", &r.seen});
  groups.push_back({"unseen average", &r.unseen});
  const int label_w = 22, col_w = 9;
  std::ostringstream out;
  long drives = r.seen.drives + r.unseen.drives;
  out << "gaze eval " << path << ": " << drives << (drives == 1 ? " drive, " : " drives, ") << r.tracks.size()
      << (r.tracks.size() == 1 ? " track" : " tracks") << "; KL and CC against the real gaze map at " << s.width << "x"
      << s.height << " (W x H)\n\n";
  auto row = [&](const std::string& label, auto&& fill) {
    std::ostringstream line;
    line << std::left << std::setw(label_w) << label;
    for (const auto& g : groups) fill(line, g);
    std::string text = line.str();
    text.erase(text.find_last_not_of(' ') + 1);
    out << text << "\n";
  };
  row("", [&](std::ostream& cells, const Group& g) { cells << std::setw(2 * col_w) << g.title; });
  row("", [&](std::ostream& cells, const Group&) { cells << std::setw(col_w) << "KL" << std::setw(col_w) << "CC"; });
  row("centre blob", [&](std::ostream& cells, const Group& g) {
    cells << std::setw(col_w) << cell(g.g->blob.kl()) << std::setw(col_w) << cell(g.g->blob.cc());
  });
  row("estimated", [&](std::ostream& cells, const Group& g) {
    cells << std::setw(col_w) << cell(g.g->estimated.kl()) << std::setw(col_w) << cell(g.g->estimated.cc());
  });
  row("frames compared",
      [&](std::ostream& cells, const Group& g) { cells << std::setw(2 * col_w) << g.g->frames_with_gaze; });
  row("frames without gaze",
      [&](std::ostream& cells, const Group& g) { cells << std::setw(2 * col_w) << g.g->frames_without_gaze; });
  if (r.seen.estimated.frames + r.unseen.estimated.frames > 0)
    row("frames estimated",
        [&](std::ostream& cells, const Group& g) { cells << std::setw(2 * col_w) << g.g->estimated.frames; });
  if (r.seen.frames_unreadable + r.unseen.frames_unreadable > 0)
    row("frames unreadable",
        [&](std::ostream& cells, const Group& g) { cells << std::setw(2 * col_w) << g.g->frames_unreadable; });
  const long cc_undefined = r.seen.blob.cc_undefined + r.unseen.blob.cc_undefined + r.seen.estimated.cc_undefined +
                            r.unseen.estimated.cc_undefined;
  out << "\nAverages are means over frames; the seen/unseen averages are over all compared frames of their tracks.\n"
      << "Real map: the recorded map, or the valid samples of the " << shortest(s.real.window_s)
      << " s before the frame as Gaussians of sigma " << shortest(s.real.sigma_frac) << " x width.\n"
      << "Centre blob: one Gaussian of sigma " << shortest(s.blob_sigma_frac) << " x width at the centre.\n";
  if (cc_undefined > 0)
    out << "CC was undefined (a constant map) and counted as 0 on " << cc_undefined << " comparisons.\n";
  const bool any_estimate = r.seen.estimated.frames + r.unseen.estimated.frames > 0;
  for (const auto& note : r.estimated_notes) out << "estimated: " << (any_estimate ? "" : "n/a, ") << note << "\n";
  std::cout << out.str();
}

int run_eval(const EvalOptions& o) {
  const fs::path path = o.path;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), 0, "", "not found (expected a dataset or a drive folder)");
  const auto size = parse_map_size(o.size);  // validated by the option's check already

  std::optional<Dataset> dataset;
  std::vector<fs::path> drive_dirs;
  Problems dataset_problems;
  if (is_drive_folder(path)) {
    drive_dirs.push_back(path);
    if (auto parent = dataset_of_drive(path)) {
      Problems ignored;
      try {
        dataset.emplace(Dataset::open(*parent, ignored));
      } catch (const InputError&) {
      }
    }
  } else if (is_dataset_folder(path)) {
    dataset.emplace(Dataset::open(path, dataset_problems));
    drive_dirs = dataset->drive_dirs();
  } else {
    throw InputError(path.string(), 0, "", "expected a dataset (folders of drives) or a drive folder, found neither");
  }
  if (drive_dirs.empty()) throw InputError(path.string(), 0, "", "expected at least one drive folder, found none");

  GazeEvalOptions options;
  options.stats.width = size->width;
  options.stats.height = size->height;
  if (!o.gaze_model.empty()) require_usable_gaze_model(o.gaze_model, "--gaze-model");
  options.gaze_model = gaze_model_for(o.gaze_model.empty() ? std::nullopt : std::optional<fs::path>(o.gaze_model),
                                      dataset ? &*dataset : nullptr, MissingGazeModel::none);

  std::optional<Progress> progress;
  GazeEvalResult r = evaluate_gaze(drive_dirs, dataset ? &*dataset : nullptr, options,
                                   [&](long done, long total, const std::string& drive) {
                                     if (!progress) progress.emplace("gaze eval", total);
                                     progress->update(done, drive);
                                   });
  if (progress) progress->finish();
  if (!o.gaze_model.empty())
    for (const auto& note : r.estimated_notes) std::cerr << "gazedrop gaze eval: note: " << note << "\n";
  Problems all = dataset_problems;
  all.append(r.problems);
  print_problems(all);

  if (o.json) {
    ojson j;
    j["dataset"] = path.string();
    j["size"] = {{"width", options.stats.width}, {"height", options.stats.height}};
    j["real_map"] = {{"window_s", options.stats.real.window_s}, {"sigma_frac", options.stats.real.sigma_frac}};
    j["blob_sigma_frac"] = options.stats.blob_sigma_frac;
    j["averages"] = "mean over frames; seen/unseen over all compared frames of their tracks";
    ojson tracks = ojson::object();
    for (const auto& t : r.tracks) {
      ojson g = group_json(t.result);
      tracks[t.name] = ojson{{"split", to_string(t.split)}};
      tracks[t.name].update(g);
    }
    j["tracks"] = tracks;
    j["seen"] = group_json(r.seen);
    j["unseen"] = group_json(r.unseen);
    j["estimated_source"] = r.estimated_notes;
    j["drives_failed"] = r.drives_failed;
    std::cout << j.dump(2) << "\n";
  } else {
    print_table(r, path.string(), options.stats);
  }
  return r.drives_failed > 0 || dataset_problems.has_errors() ? exit_failed : exit_ok;
}

}  // namespace

void add_gaze_eval_command(CLI::App& gaze, CommandTable& table) {
  auto opts = std::make_shared<EvalOptions>();
  CLI::App* sub =
      gaze.add_subcommand("eval",
                          "The paper's Table 1: KL and CC of the centre blob and of the estimated gaze maps "
                          "against the real ones, per track and for seen/unseen tracks (read-only)");
  sub->add_option("DATASET", opts->path, "A dataset folder (or a single drive folder)")->required();
  sub->add_option("--gaze-model", opts->gaze_model,
                  "Gaze model to estimate maps with (default: the dataset's gaze_model)");
  sub->add_option("--size", opts->size,
                  "Comparison resolution W x H; the real maps, the blob and the estimates are taken at it")
      ->default_str("128x64")
      ->check(CLI::Validator(
          [](std::string& s) {
            return parse_map_size(s) ? std::string() : "expected WxH with W and H in 1..4096, found '" + s + "'";
          },
          "WxH"));
  sub->add_flag("--json", opts->json, "Print one JSON object instead of the table");
  sub->footer(
      "Frames without gaze (no recorded map, no valid sample in the window) are skipped and counted. Estimated maps "
      "come from the gaze model's cache in each drive's .gazedrop/ (`gazedrop gaze estimate`), else from the gaze "
      "model itself (--gaze-model, else the dataset's gaze_model; nothing is written), else from the newest cache; the "
      "estimated row is n/a without any.\nExit status: 0 = ok (warnings allowed), 1 = a drive or the dataset was "
      "refused, 2 = usage "
      "error.");
  table.add(sub, [opts] { return guarded([&] { return run_eval(*opts); }); });
}

}  // namespace gd::app
