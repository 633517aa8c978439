#include "core/infer/predictor.hpp"

#include <algorithm>

#include "core/input/batch_builder.hpp"

namespace gd {

Predictor::Predictor(nn::DrivingModel model, PredictionSettings settings, EstimatedMapFn estimated)
    : pool_(settings.threads), model_(std::move(model)), settings_(settings), estimated_(std::move(estimated)) {
  model_.follow->set_pool(pool_);
  if (model_.overtake) model_.overtake->set_pool(pool_);
}

GazeProvider Predictor::gaze_provider() const {
  return GazeProvider(gaze_variant(), model_.info.input, {}, estimated_);
}

void Predictor::predict_prepared(const PreparedFrames& frames, std::span<const std::size_t> indices,
                                 std::span<FramePrediction> out, const std::atomic<bool>* cancel) {
  const float dp = model_.info.dp;
  const int batch = settings_.batch, passes = settings_.mc_passes;
  BatchBuilder builder(frames, dp, batch);
  // Group by network so that each batch runs one network.
  for (int net = 0; net < 2; ++net) {
    std::vector<std::size_t> pos;  // positions into indices/out
    for (std::size_t k = 0; k < indices.size(); ++k)
      if (static_cast<int>(frames.refs()[indices[k]].network) == net) pos.push_back(k);
    const bool overtake = net == 1;
    nn::PilotNet& network = model_.network_for(overtake);
    const int served_by = overtake && model_.overtake ? 1 : 0;
    std::vector<std::size_t> chunk_idx;
    std::vector<std::uint32_t> ids;
    for (std::size_t at = 0; at < pos.size(); at += static_cast<std::size_t>(batch)) {
      if (cancel && *cancel) return;
      const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(batch), pos.size() - at);
      chunk_idx.clear();
      ids.clear();
      for (std::size_t j = 0; j < n; ++j) {
        chunk_idx.push_back(indices[pos[at + j]]);
        ids.push_back(static_cast<std::uint32_t>(frames.refs()[indices[pos[at + j]]].frame));
      }
      nn::PilotNetBatch b = builder.build(chunk_idx);
      nn::ConstTensor y = network.predict(b);
      for (std::size_t j = 0; j < n; ++j) {
        FramePrediction& p = out[pos[at + j]];
        p.deterministic = y.data[j];
        p.network = served_by;
        p.drop_rate = builder.expected_drop_rate(static_cast<int>(j));
        p.gaze_fallback = frames.gaze_fallback(chunk_idx[j]);
        p.mc_passes = 0;
      }
      if (passes > 0) {
        samples_.resize(n * static_cast<std::size_t>(passes));
        mean_.resize(n);
        var_.resize(n);
        network.mc_forward(b, {passes, settings_.seed, ids.data(), 64}, samples_);
        nn::mc_statistics(samples_, passes, {mean_.data(), n}, {var_.data(), n});
        for (std::size_t j = 0; j < n; ++j) {
          FramePrediction& p = out[pos[at + j]];
          p.mc_mean = mean_[j];
          p.mc_var = var_[j];
          p.mc_passes = passes;
        }
      }
    }
  }
}

std::vector<FramePrediction> Predictor::predict_frames(const Drive& drive, const Segments& segments,
                                                       std::span<const long> frames, Problems& problems,
                                                       const std::atomic<bool>* cancel,
                                                       std::vector<std::string>* skipped) {
  std::vector<std::string> why(frames.size());
  std::vector<FrameRef> refs;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const long f = frames[i];
    if (const Problem* bad = drive.bad_frame(f)) {  // a placeholder row or a missing file: nothing to read
      why[i] = bad->str();
      problems.add({Severity::warning, bad->file, bad->line, bad->field, bad->message + " (frame skipped)"});
      continue;
    }
    FrameRef r;
    r.frame = f;
    r.steering = static_cast<float>(drive.frames()[static_cast<std::size_t>(f)].steering);
    r.network = in_segment(segments, f, SegmentKind::overtake) ? NetworkKind::overtake : NetworkKind::follow;
    refs.push_back(r);
  }
  std::vector<DriveInput> inputs = {{&drive, segments, TrackSplit::seen}};
  GazeProvider gaze = gaze_provider();
  Problems prepare_problems;
  PreparedFrames prepared =
      PreparedFrames::build(inputs, refs, model_.info.input, gaze, prepare_problems, nullptr, cancel, 1);
  problems.append(prepare_problems);
  std::vector<FramePrediction> out(frames.size());
  std::vector<std::size_t> idx(prepared.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::vector<FramePrediction> got(prepared.size());
  predict_prepared(prepared, idx, got, cancel);
  const bool cancelled = cancel && *cancel;
  // Map back: prepared frames keep their order, minus the ones that failed.
  std::size_t k = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (k < prepared.size() && prepared.refs()[k].frame == frames[i]) {
      out[i] = got[k++];
    } else if (why[i].empty() && !cancelled) {
      // Not prepared: its image (or gaze map) failed; the problem names its file.
      const std::string stem = frame_file_stem(frames[i]);
      for (const auto& p : prepare_problems.items())
        if (why[i].empty() && p.file.find(stem) != std::string::npos) why[i] = p.str();
      if (why[i].empty()) why[i] = "frame " + std::to_string(frames[i]) + ": cannot be prepared";
    }
  }
  if (skipped) *skipped = std::move(why);
  return out;
}

std::unique_ptr<Predictor> load_predictor(const std::filesystem::path& model, PredictionSettings settings,
                                          Problems* warnings, EstimatedMapFn estimated) {
  nn::ThreadPool loader(1);
  nn::DrivingModel m = nn::load_driving_model(model, loader, warnings);
  return std::make_unique<Predictor>(std::move(m), settings, std::move(estimated));
}

}  // namespace gd
