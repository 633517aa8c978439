// `gazedrop gaze estimate DATASET --model GAZEMODEL [--force] [--json]`: runs a gaze model over every frame
// of every drive (seen and unseen) and caches the estimated maps in each drive's `.gazedrop/`, keyed by
// the model's identity (core/gaze/gaze_cache.hpp). A drive whose cache is already valid for the model is
// skipped (unless --force); a cache folder that cannot be written is skipped with a note, a cache that
// fails while being written (a full disk) is an error.
#include <future>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/command_gaze.hpp"
#include "app/interrupt.hpp"
#include "core/drive/dataset.hpp"
#include "core/gaze/gaze_cache.hpp"
#include "core/infer/estimate_drive.hpp"
#include "core/util/fs.hpp"

namespace gd::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct EstimateArgs {
  std::string dataset, model;
  int threads = 2;
  bool force = false, json = false;
};

int run_gaze_estimate(const EstimateArgs& a) {
  const fs::path path = a.dataset;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), 0, "", "not found (expected a dataset or a drive folder)");
  std::vector<fs::path> dirs;
  Problems problems;
  if (is_drive_folder(path)) {
    dirs.push_back(path);
  } else if (is_dataset_folder(path)) {
    dirs = Dataset::open(path, problems).drive_dirs();
  } else {
    throw InputError(path.string(), 0, "", "expected a dataset (folders of drives) or a drive folder, found neither");
  }
  if (dirs.empty()) throw InputError(path.string(), 0, "", "expected at least one drive folder, found none");
  nn::GazeEstimator estimator(a.model, a.threads, 16);  // InputError naming the file and the check
  std::vector<Drive> drives;
  long total = 0;
  json rows = json::array();
  long failed = 0;
  for (const auto& dir : dirs) {
    Problems p;
    try {
      drives.push_back(Drive::open(dir, p, 16u << 20));
      total += drives.back().has_images() ? drives.back().frame_count() : 0;
    } catch (const InputError&) {
      problems.append(p);
      ++failed;
      rows.push_back({{"drive", dir.string()}, {"status", "refused"}});
    }
  }
  std::cerr << "gazedrop gaze estimate: " << drives.size() << " drives, " << total << " frames with "
            << fs::path(a.model).filename().string() << " (" << estimator.identity() << ")\n";
  InterruptGuard interrupt;
  Progress progress("estimating", total);
  long done = 0, estimated = 0;
  // A drive's cache is written on a thread of its own while the next drive is estimated: the write
  // (the CRC, some 65 MB, fsync) would otherwise leave one core idle for a fifth of a second a drive.
  struct Written {
    bool ok = false, failed = false;
    long frames = 0;
    std::string note;
  };
  std::future<Written> pending;  // the cache of pending_drive, reported in rows[pending_row]
  const Drive* pending_drive = nullptr;
  std::size_t pending_row = 0;
  auto collect = [&] {
    if (!pending.valid()) return;
    const Written w = pending.get();
    json& row = rows[pending_row];
    if (w.failed) {
      row["status"] = "failed";
      row["note"] = w.note;
      problems.error(row["cache"].get<std::string>(), 0, "", "cannot write the cache: " + w.note);
    } else if (w.ok) {
      row["status"] = "estimated";
      row["frames"] = w.frames;
      estimated += w.frames;
    } else {
      row["status"] = "skipped";
      row["note"] = w.note;
      problems.warning(pending_drive->path().string(), 0, "", w.note);
    }
  };
  for (const Drive& d : drives) {
    json row = {{"drive", d.folder_name()}};
    const fs::path cache = estimated_gaze_cache_path(d.path(), estimator.identity());
    row["cache"] = cache.string();
    if (!d.has_images()) {
      row["status"] = "skipped";
      row["note"] = "no images (frames: none): nothing to estimate from";
      rows.push_back(row);
      continue;
    }
    if (!a.force && read_estimated_gaze_cache(d, estimator.identity())) {
      row["status"] = "up to date";
      done += d.frame_count();
      progress.update(done, d.folder_name());
      rows.push_back(row);
      continue;
    }
    const long before = done;
    EstimatedGazeMaps maps = estimate_drive_gaze(
        d, estimator, problems, [&](long k) { progress.update(before + k, d.folder_name()); }, &InterruptGuard::flag());
    if (InterruptGuard::flag()) {
      collect();
      progress.finish();
      std::cerr << "gazedrop gaze estimate: interrupted; " << d.folder_name()
                << " was not cached (the drives before it are)\n";
      return exit_failed;
    }
    done += d.frame_count();
    collect();
    rows.push_back(row);
    pending_drive = &d;
    pending_row = rows.size() - 1;
    pending = std::async(std::launch::async, [&d, maps = std::move(maps)] {
      Written w;
      try {
        w.ok = write_estimated_gaze_cache(d, maps, &w.note);
        w.frames = maps.count();
      } catch (const IoError& e) {  // e.g. a full disk: the user asked for this cache, it is an error
        w.failed = true;
        w.note = e.what();
      }
      return w;
    });
  }
  collect();
  progress.finish();
  print_problems(problems);
  if (a.json) {
    std::cout << json{{"model", a.model},
                      {"identity", estimator.identity()},
                      {"frames_estimated", estimated},
                      {"drives", rows}}
                     .dump(2)
              << "\n";
  } else {
    for (const auto& r : rows) {
      std::cout << r["drive"].get<std::string>() << ": " << r["status"].get<std::string>();
      if (r.contains("frames"))
        std::cout << ", " << r["frames"].get<long>() << " frames -> " << r["cache"].get<std::string>();
      if (r.contains("note")) std::cout << " (" << r["note"].get<std::string>() << ")";
      std::cout << "\n";
    }
    std::cout << estimated << " frames estimated with " << a.model << "\n";
  }
  return failed > 0 || problems.has_errors() ? exit_failed : exit_ok;
}

}  // namespace

void add_gaze_estimate_command(CLI::App& gaze, CommandTable& table) {
  auto a = std::make_shared<EstimateArgs>();
  CLI::App* sub = gaze.add_subcommand(
      "estimate", "Cache the estimated gaze maps of every drive of a dataset (in each drive's .gazedrop/)");
  sub->add_option("DATASET", a->dataset, "A dataset folder (or one drive)")->required();
  sub->add_option("--model", a->model, "The gaze model (.gdm, from gazedrop gaze train)")->required();
  sub->add_option("--threads", a->threads, "Threads (default 2)")->check(CLI::Range(1, 64));
  sub->add_flag("--force", a->force, "Estimate again even where the cache is valid for this model");
  sub->add_flag("--json", a->json, "Print the result as JSON");
  sub->footer(
      "The cache is keyed by the gaze model's content and stamped with the drive's, so it is never stale; .gazedrop/ "
      "is "
      "safe to delete. A folder that cannot be written is skipped with a note. The TUI, exports, gaze eval, "
      "train --variant estimated and eval --test-gaze estimated read it.\n"
      "Exit status: 0 = ok (warnings allowed), 1 = the model or a drive was refused, a cache could not be written (a "
      "full disk), or "
      "interrupted, 2 = usage error.");
  table.add(sub, [a] { return guarded([&] { return run_gaze_estimate(*a); }); });
}

}  // namespace gd::app
