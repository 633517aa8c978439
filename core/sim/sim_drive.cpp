#include "core/sim/sim_drive.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/drive/dataset.hpp"
#include "core/drive/drive_lock.hpp"
#include "core/drive/drive_writer.hpp"
#include "core/sim/gaze_model.hpp"
#include "core/sim/rng.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "core/util/json_parse.hpp"

namespace gd::sim {

namespace fs = std::filesystem;

namespace {

double round_to(double v, double scale) { return std::round(v * scale) / scale; }

std::uint64_t name_hash(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace

std::string drive_name(const std::string& track, int trial) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "_%02d", trial);
  return track + buf;
}

std::uint64_t drive_seed(std::uint64_t run_seed, const std::string& track, int trial) {
  return hash_key({run_seed, name_hash(track), static_cast<std::uint64_t>(trial)});
}

double road_length_for(const DriveSpec& spec) {
  return track_style(spec.track).cruise_speed * 1.15 * spec.seconds + 2500;
}

DriveLog simulate_drive(const DriveSpec& spec, DriveWriter* writer, std::shared_ptr<const Track> track,
                        const std::function<void(long, long)>& progress, bool keep_frames) {
  if (!track) track = Track::make(spec.track, road_length_for(spec));
  const std::uint64_t seed = drive_seed(spec.seed, spec.track, spec.trial);
  ScenarioConfig config;
  config.track = spec.track;
  config.seed = seed;
  config.traffic = spec.traffic;
  config.fps = spec.fps;
  config.width = spec.width;
  config.height = spec.height;
  config.road_length = track->road().length();
  Scenario sc(config, track);
  ExpertOptions eo;
  eo.seed = hash_key({seed, 1});
  eo.recovery_fraction = spec.recovery;
  ExpertDriver expert(eo);
  expert.reset(sc);
  GazeModel gaze(hash_key({seed, 2}));
  sc.set_tick_observer(60, [&](const Scenario& s) { gaze.sample(s, expert.intent()); });

  const long n = std::max(1L, std::lround(spec.seconds * spec.fps));
  DriveLog log;
  if (keep_frames) log.frames.reserve(static_cast<std::size_t>(n));
  log.frame_count = n;
  log.steering_min = 1e9;
  log.steering_max = -1e9;
  cv::Mat image;
  for (long i = 0; i < n; ++i) {
    const ExpertDecision d = expert.decide(sc);
    FrameLog f;
    f.row.t = static_cast<double>(i) / spec.fps;
    f.row.steering = round_to(d.label_deg, 1e4);
    f.row.speed = round_to(sc.ego().speed, 1e3);
    f.row.overtake_button = d.overtake_button;
    f.row.recovery = d.recovery;
    f.status = sc.status();
    f.intent = expert.intent();
    if (writer) {
      sc.render(image);
      writer->add_frame(f.row, image);
    }
    log.overtake_frames += f.row.overtake_button ? 1 : 0;
    log.steering_min = std::min(log.steering_min, f.row.steering);
    log.steering_max = std::max(log.steering_max, f.row.steering);
    if (keep_frames) log.frames.push_back(f);
    sc.set_cruise_speed(d.cruise_speed);
    const EgoStatus& st = sc.step(d.steering_deg);
    if (st.infraction != Infraction::none) sc.respawn();  // keeps the drive going; counted below
    if (progress) progress(i + 1, n);
  }
  log.gaze = gaze.take_samples();
  for (GazeSample& g : log.gaze) {
    if (!g.valid) continue;
    g.x = static_cast<float>(round_to(g.x, 1e5));
    g.y = static_cast<float>(round_to(g.y, 1e5));
  }
  log.gaze_target_counts = gaze.target_counts();
  log.overtakes = expert.intent().overtakes_completed;
  log.recovery_frames = expert.recovery_frames();
  log.off_road = sc.status().off_road_count;
  log.collisions = sc.status().collision_count;
  if (writer) {
    writer->set_gaze(log.gaze);
    writer->set_recovery_column(true);
    writer->finish();
  }
  return log;
}

namespace {

void validate(const DatasetSpec& spec) {
  Problems p;
  if (spec.tracks.empty()) p.error("", 0, "--tracks", "expected at least one of T1..T5, found none");
  for (const auto& t : spec.tracks) {
    try {
      track_style(t);
    } catch (const InputError&) {
      p.error("", 0, "--tracks", "expected track names among T1, T2, T3, T4, T5, found '" + t + "'");
    }
  }
  for (std::size_t i = 0; i < spec.tracks.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (spec.tracks[i] == spec.tracks[j])
        p.error("", 0, "--tracks", "expected each track once, found '" + spec.tracks[i] + "' twice");
  if (spec.trials < 1 || spec.trials > 99)
    p.error("", 0, "--trials", "expected 1..99 trials, found " + std::to_string(spec.trials));
  const DriveSpec& d = spec.drive;
  if (!(d.seconds > 0) || d.seconds > 36000)
    p.error("", 0, "--seconds", "expected a duration in (0, 36000] s, found " + shortest(d.seconds));
  if (!(d.recovery >= 0) || d.recovery > 0.8)
    p.error("", 0, "--recovery", "expected a fraction in [0, 0.8], found " + shortest(d.recovery));
  const double ticks = Scenario::tick_rate / d.fps;
  if (!(d.fps > 0) || std::fabs(ticks - std::round(ticks)) > 1e-9 * ticks || ticks < 1)
    p.error("", 0, "--fps",
            "expected a frame rate that divides 600 (e.g. 10, 12, 15, 20, 24, 25, 30, 40, 50, 60), found " +
                shortest(d.fps));
  if (d.width < 16 || d.height < 8 || d.width > 4096 || d.height > 4096)
    p.error("", 0, "--width/--height",
            "expected 16x8 to 4096x4096 pixels, found " + std::to_string(d.width) + "x" + std::to_string(d.height));
  if (p.has_errors()) throw InputError(p);
}

// The model entries (and unknown keys) of an existing dataset.json, to keep them on rewrite.
DatasetMeta existing_dataset_meta(const fs::path& dir) {
  DatasetMeta m;
  std::error_code ec;
  const fs::path path = dir / "dataset.json";
  if (!fs::exists(path, ec)) return m;
  // parse_json refuses what any dataset.json reader refuses (too deep, duplicate keys, bad JSON).
  const nlohmann::json j = parse_json(read_file(path), path.string());
  if (!j.is_object())
    throw InputError(path.string(), 0, "", "expected a JSON object, found " + std::string(j.type_name()));
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "model" && it->is_string())
      m.model = it->get<std::string>();
    else if (it.key() == "gaze_model" && it->is_string())
      m.gaze_model = it->get<std::string>();
    else if (it.key() != "format" && it.key() != "seen" && it.key() != "unseen")
      m.extra[it.key()] = it.value();
  }
  return m;
}

}  // namespace

std::vector<DatasetDrive> generate_dataset(const DatasetSpec& spec,
                                           const std::function<void(const std::string&, long, long)>& progress) {
  validate(spec);
  std::error_code ec;
  if (fs::exists(spec.out, ec)) {
    if (!fs::is_directory(spec.out, ec))
      throw InputError(spec.out.string(), 0, "--out", "expected a folder for the dataset, found a file");
    if (!fs::is_empty(spec.out, ec) && !spec.force)
      throw InputError(spec.out.string(), 0, "--out",
                       "expected an empty or new folder, found one with files in it (use --force to replace the drives "
                       "it would write)");
  }
  DatasetMeta meta = spec.force ? existing_dataset_meta(spec.out) : DatasetMeta{};
  if (spec.force) {
    // Labels are the user's work: never replace a drive that holds them, nor one open in an editor.
    Problems p;
    for (const std::string& name : spec.tracks)
      for (int trial = 1; trial <= spec.trials; ++trial) {
        const fs::path dir = spec.out / drive_name(name, trial);
        for (const char* file : {"labels.json", "labels.journal"})
          if (fs::exists(dir / file, ec))
            p.error(dir.string(), 0, "",
                    std::string("expected a drive without labels to replace, found ") + file +
                        " (move the labels or the folder away first; --force never deletes labels)");
        if (fs::exists(dir / ".lock", ec)) {
          try {
            DriveLock probe = DriveLock::acquire(dir);
          } catch (const InputError& e) {
            for (const auto& x : e.problems().items()) p.add(x);
          }
        }
      }
    if (p.has_errors()) throw InputError(p);
  }
  const bool created_out = !fs::exists(spec.out, ec);
  fs::create_directories(spec.out, ec);
  if (ec) throw IoError(spec.out.string() + ": cannot create the folder: " + ec.message());

  std::vector<DatasetDrive> out;
  // Each drive is written into a hidden folder beside its target and renamed into place when whole,
  // so that a failure (a full disk) leaves no partial drive; a new dataset folder is removed then.
  fs::path tmp;
  try {
    for (const std::string& name : spec.tracks) {
      DriveSpec ds = spec.drive;
      ds.track = name;
      auto track = Track::make(name, road_length_for(ds));
      for (int trial = 1; trial <= spec.trials; ++trial) {
        ds.trial = trial;
        DriveMeta m;
        m.name = drive_name(name, trial);
        m.track = name;
        m.source = spec.source;
        m.fps = ds.fps;
        m.width = ds.width;
        m.height = ds.height;
        m.frames = FrameKind::png;
        m.gaze = GazeInfo{60.0, "simulated eye tracker", "recorded"};
        const fs::path final_dir = spec.out / m.name;
        tmp = spec.out / ("." + m.name + ".tmp." + std::to_string(::getpid()));
        fs::remove_all(tmp, ec);
        DriveWriter writer(tmp, m, false);
        writer.set_png_compression(spec.png_compression);
        writer.set_png_strategy(cv::IMWRITE_PNG_STRATEGY_RLE);
        const std::string label = m.name;
        DriveLog log = simulate_drive(
            ds, &writer, track,
            [&](long done, long total) {
              if (progress) progress(label, done, total);
            },
            false);
        {
          DriveLock lock;  // the drive replaced is not opened by an editor meanwhile
          if (fs::exists(final_dir / ".lock", ec)) lock = DriveLock::acquire(final_dir);
          if (fs::exists(final_dir, ec)) fs::remove_all(final_dir, ec);
          if (ec) throw IoError(final_dir.string() + ": cannot replace the old drive: " + ec.message());
          fs::rename(tmp, final_dir, ec);
          if (ec) throw IoError(final_dir.string() + ": cannot move the new drive into place: " + ec.message());
        }
        tmp.clear();
        fsync_directory(spec.out);
        DatasetDrive r;
        r.name = m.name;
        r.track = name;
        r.frames = log.frame_count;
        r.overtakes = log.overtakes;
        r.recovery_frames = log.recovery_frames;
        r.overtake_frames = log.overtake_frames;
        r.steering_min = log.steering_min;
        r.steering_max = log.steering_max;
        r.gaze_samples = static_cast<long>(log.gaze.size());
        for (const auto& g : log.gaze) r.gaze_valid += g.valid ? 1 : 0;
        out.push_back(r);
      }
    }
  } catch (const IoError& e) {
    std::string what = e.what();
    const std::string t = tmp.string();
    if (!t.empty()) {
      fs::remove_all(tmp, ec);
      // Name the file as the user knows it: the drive's, not the hidden folder's.
      const std::string final_dir =
          (tmp.parent_path() / tmp.filename().string().substr(1, tmp.filename().string().rfind(".tmp.") - 1)).string();
      for (std::size_t at; (at = what.find(t)) != std::string::npos;) what.replace(at, t.size(), final_dir);
    }
    if (created_out) fs::remove_all(spec.out, ec);
    throw IoError(what + (created_out ? " (nothing was kept: " + spec.out.string() + " is removed)"
                                      : " (the drives written before stay; this one was not kept)"));
  } catch (...) {
    if (!tmp.empty()) fs::remove_all(tmp, ec);
    if (created_out) fs::remove_all(spec.out, ec);
    throw;
  }
  meta.seen.clear();
  meta.unseen.clear();
  for (const auto& t : track_names()) (track_style(t).seen ? meta.seen : meta.unseen).push_back(t);
  try {
    write_dataset_json(spec.out, meta);
  } catch (const IoError& e) {
    if (created_out) fs::remove_all(spec.out, ec);
    throw IoError(std::string(e.what()) +
                  (created_out ? " (nothing was kept: " + spec.out.string() + " is removed)" : ""));
  }
  return out;
}

}  // namespace gd::sim
