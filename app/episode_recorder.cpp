#include "app/episode_recorder.hpp"

#include <cmath>
#include <cstdio>

#include "core/labels/label_store.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"

namespace gd::app {

namespace fs = std::filesystem;

std::string episode_name(const std::string& track, int episode) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "_e%02d", episode + 1);
  return track + buf;
}

EpisodeRecorder::EpisodeRecorder(const fs::path& dir, const RecordingInfo& info, const sim::ClosedLoopConfig& c,
                                 int episode, const ModelPolicy* model, bool force)
    : dir_(dir), fps_(c.fps), model_(model) {
  DriveMeta meta;
  meta.name = dir.filename().string();
  meta.track = c.track;
  meta.source = info.source;
  meta.fps = c.fps;
  meta.width = c.width;
  meta.height = c.height;
  meta.gaze = GazeInfo{60, "simulated eye tracker", "recorded"};
  meta.extra["closed_loop"] = {
      {"policy", info.policy}, {"episode", episode + 1}, {"seed", c.seed}, {"km", c.km}, {"traffic", info.traffic}};
  writer_ = std::make_unique<DriveWriter>(dir, meta, force);
  writer_->set_png_strategy(3);  // RLE: see DriveWriter::set_png_strategy
  table_ = "frame,t,command,prediction,mc_var,lateral,infraction\n";
}

void EpisodeRecorder::frame(const sim::ClosedLoopFrame& f) {
  const sim::EgoStatus& st = f.input.status();
  FrameRow row;
  row.t = static_cast<double>(f.input.frame()) / fps_;
  row.steering = std::round(f.input.expert_steering() * 1e4) / 1e4;
  row.speed = std::round(st.speed * 1e3) / 1e3;
  row.overtake_button = f.input.overtake();
  writer_->add_frame(row, f.input.view());
  overtake_.push_back(row.overtake_button);
  const FramePrediction* p = model_ ? &model_->last() : nullptr;
  table_ += std::to_string(f.input.frame()) + "," + shortest(row.t) + "," + shortest(f.command) + "," +
            (p ? shortest(p->deterministic) : "") + "," + (p && p->mc_passes > 0 ? shortest(p->mc_var) : "") + "," +
            shortest(std::round(st.lateral * 1e3) / 1e3 + 0.0) + "," +
            (f.infraction ? to_string(f.infraction->kind) : "") + "\n";
  if (f.infraction) infractions_.push_back(f.input.frame());
}

void EpisodeRecorder::finish(std::vector<GazeSample> gaze) {
  writer_->set_gaze(std::move(gaze));
  writer_->set_recovery_column(false);
  writer_->finish();
  atomic_write_file(dir_ / "closed_loop.csv", table_);
  if (infractions_.empty()) return;
  Problems problems;
  const long n = static_cast<long>(overtake_.size());
  LabelStore labels = LabelStore::open(dir_, n, overtake_, true, problems);
  for (long f : infractions_) {
    const long start = std::max(0L, f - std::lround(fps_)), end = std::min(n, f + 1);
    labels.apply(LabelEdit::add({SegmentKind::exclude, start, end}));
  }
  labels.save();
}

}  // namespace gd::app
