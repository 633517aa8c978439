#include "app/report/report_eval.hpp"

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/infer/predictor.hpp"

namespace gd::app {

using nlohmann::json;

namespace {

struct Sums {
  long frames = 0, mc_frames = 0, no_gaze = 0;
  double err = 0, zero = 0, drop = 0, mc_err = 0, mc_det_err = 0, mc_var = 0;
  static json mean(double sum, long n) { return n > 0 ? json(sum / static_cast<double>(n)) : json(nullptr); }
  json to_json() const {
    return {{"frames", frames},
            {"mae", mean(err, frames)},
            {"zero_mae", mean(zero, frames)},
            {"drop_rate", mean(drop, frames)},
            {"no_gaze", no_gaze},
            {"mc_frames", mc_frames},
            {"mc_mae", mean(mc_err, mc_frames)},
            {"mc_det_mae", mean(mc_det_err, mc_frames)},
            {"mc_var", mean(mc_var, mc_frames)}};
  }
};

}  // namespace

json evaluate_open_loop(const std::filesystem::path& model, const TrainingSet& data, const OpenLoopSettings& s,
                        const std::atomic<bool>* cancel) {
  const PreparedFrames& frames = data.frames();
  std::vector<std::size_t> all, mc;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const SampleSplit split = frames.refs()[i].split;
    if (split == SampleSplit::train) continue;
    // Every n-th evaluated frame: the frames are in drive order, so each split and track gets its share.
    if ((all.size() % static_cast<std::size_t>(s.mc_stride)) == 0) mc.push_back(i);
    all.push_back(i);
  }
  PredictionSettings det;
  det.mc_passes = 0;
  det.threads = s.threads;
  det.test_gaze = s.test_gaze;
  std::vector<FramePrediction> out(all.size()), mc_out(mc.size());
  load_predictor(model, det)->predict_prepared(frames, all, out, cancel);
  if (s.mc_passes > 0) {
    PredictionSettings ps = det;
    ps.mc_passes = s.mc_passes;
    load_predictor(model, ps)->predict_prepared(frames, mc, mc_out, cancel);
  }
  Sums seen, unseen;
  std::map<std::string, Sums> tracks;
  auto sums_of = [&](std::size_t i, Sums*& split, Sums*& track) {
    const FrameRef& r = frames.refs()[i];
    split = r.split == SampleSplit::test ? &unseen : &seen;
    track = &tracks[data.drive(r.drive).meta().track];
  };
  for (std::size_t k = 0; k < all.size(); ++k) {
    Sums *a = nullptr, *b = nullptr;
    sums_of(all[k], a, b);
    const float target = frames.refs()[all[k]].steering;
    for (Sums* t : {a, b}) {
      ++t->frames;
      t->err += std::fabs(out[k].deterministic - target);
      t->zero += std::fabs(target);
      t->drop += out[k].drop_rate;
      t->no_gaze += out[k].gaze_fallback;
    }
  }
  for (std::size_t k = 0; k < mc.size() && s.mc_passes > 0; ++k) {
    Sums *a = nullptr, *b = nullptr;
    sums_of(mc[k], a, b);
    const float target = frames.refs()[mc[k]].steering;
    for (Sums* t : {a, b}) {
      ++t->mc_frames;
      t->mc_err += std::fabs(mc_out[k].mc_mean - target);
      t->mc_det_err += std::fabs(mc_out[k].deterministic - target);
      t->mc_var += mc_out[k].mc_var;
    }
  }
  json tj = json::object();
  for (const auto& [name, t] : tracks) tj[name] = t.to_json();
  return {{"seen", seen.to_json()}, {"unseen", unseen.to_json()}, {"tracks", tj}};
}

}  // namespace gd::app
