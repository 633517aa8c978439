// A driving model as a closed-loop policy: each rendered frame is prepared as for prediction on a
// drive (crop, resize, the variant's gaze map through the same crop), the network is chosen by the
// expert's overtake command, and the deterministic prediction (or, with MC passes, their mean) is
// the steering. The real variant reads the simulated eye tracker; the estimated one runs the gaze
// network on the frame.
#pragma once
#include <filesystem>
#include <memory>

#include "core/infer/predictor.hpp"
#include "core/nn/gaze_model.hpp"
#include "core/sim/closed_loop.hpp"

namespace gd::app {

class ModelPolicy {
 public:
  // `estimator` is required for the estimated variant (InputError otherwise).
  ModelPolicy(std::unique_ptr<Predictor> predictor, std::unique_ptr<nn::GazeEstimator> estimator);

  double steer(const sim::PolicyFrame& frame);
  sim::SteeringPolicy policy() {
    return [this](const sim::PolicyFrame& f) { return steer(f); };
  }
  const FramePrediction& last() const { return last_; }
  const Predictor& predictor() const { return *predictor_; }
  bool needs_eye_tracker() const { return predictor_->gaze_variant() == nn::DropoutVariant::real; }

 private:
  std::unique_ptr<Predictor> predictor_;
  std::unique_ptr<nn::GazeEstimator> estimator_;
  GazeProvider gaze_;
  FramePrediction last_;
};

// The deterministic policy of a model file, with the gaze network of `gaze_model` for the estimated
// variant (ignored for the others). Throws InputError for an unusable file.
std::unique_ptr<ModelPolicy> load_model_policy(const std::filesystem::path& model,
                                               const std::filesystem::path& gaze_model, int threads);

}  // namespace gd::app
