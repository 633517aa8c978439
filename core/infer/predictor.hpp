// Per-frame prediction with a driving model set: the deterministic prediction (F*K at the dropout
// layers) and MC dropout (T stochastic passes with fresh masks; mean and population variance), the
// network chosen by the frame's overtake label. The passes share everything before the first dropout
// layer, computed once (PilotNet::mc_forward). Masks are keyed by (seed, pass, frame index), so a
// frame's result does not depend on which frames it was batched with.
#pragma once
#include <atomic>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "core/input/frame_set.hpp"
#include "core/nn/driving_model.hpp"

namespace gd {

struct FramePrediction {
  float deterministic = NAN;          // deg
  int network = -1;                   // 0 follow, 1 overtake (the network that predicted, after fallback)
  float mc_mean = NAN, mc_var = NAN;  // deg, deg^2
  int mc_passes = 0;
  float drop_rate = NAN;       // expected 1 - mean(K), averaged over the two dropout layers
  bool gaze_fallback = false;  // the frame had no gaze of the variant's kind: the centre blob stood in
  bool known() const { return !std::isnan(deterministic); }
};

struct PredictionSettings {
  int mc_passes = 50;  // T; 0 = deterministic only
  std::uint64_t seed = 20190403;
  std::optional<nn::DropoutVariant> test_gaze;  // the gaze source at test time; default: the model's variant
  int threads = 2;
  int batch = 32;
};

class Predictor {
 public:
  // Takes the model (its networks run on the predictor's own thread pool).
  Predictor(nn::DrivingModel model, PredictionSettings settings, EstimatedMapFn estimated = nullptr);

  const nn::DrivingModelInfo& info() const { return model_.info; }
  const PredictionSettings& settings() const { return settings_; }
  nn::DropoutVariant gaze_variant() const { return settings_.test_gaze.value_or(model_.info.variant); }
  bool overtake_served_by_follow() const { return model_.overtake_served_by_follow(); }
  // The gaze source for preparing frames for this predictor.
  GazeProvider gaze_provider() const;

  // Predicts prepared frames (their refs say the network). out[i] belongs to indices[i].
  void predict_prepared(const PreparedFrames& frames, std::span<const std::size_t> indices,
                        std::span<FramePrediction> out, const std::atomic<bool>* cancel = nullptr);
  // Prepares and predicts frames of one drive; frames that cannot be decoded stay unknown and are
  // reported in `problems`, and so do the drive's bad frames (Drive::bad_frames), which are not
  // even read. `skipped`, when given, gets one entry per frame: why it stays unknown, or "".
  std::vector<FramePrediction> predict_frames(const Drive& drive, const Segments& segments,
                                              std::span<const long> frames, Problems& problems,
                                              const std::atomic<bool>* cancel = nullptr,
                                              std::vector<std::string>* skipped = nullptr);

 private:
  nn::ThreadPool pool_;
  nn::DrivingModel model_;
  PredictionSettings settings_;
  EstimatedMapFn estimated_;
  std::vector<float> samples_, mean_, var_;
};

// Loads a model for prediction (InputError naming the file for a bad one; not-trained overtake
// networks add a warning to `warnings`).
std::unique_ptr<Predictor> load_predictor(const std::filesystem::path& model, PredictionSettings settings,
                                          Problems* warnings = nullptr, EstimatedMapFn estimated = nullptr);

}  // namespace gd
