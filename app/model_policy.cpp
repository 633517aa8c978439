#include "app/model_policy.hpp"

namespace gd::app {

ModelPolicy::ModelPolicy(std::unique_ptr<Predictor> predictor, std::unique_ptr<nn::GazeEstimator> estimator)
    : predictor_(std::move(predictor)), estimator_(std::move(estimator)), gaze_(predictor_->gaze_provider()) {
  if (predictor_->gaze_variant() == nn::DropoutVariant::estimated && !estimator_)
    throw InputError("", 0, "--gaze-model", "expected a gaze network for the estimated variant, found none");
}

double ModelPolicy::steer(const sim::PolicyFrame& frame) {
  const cv::Mat& view = frame.view();
  GazeProvider::ImageSources sources;
  sources.samples = &frame.gaze();
  sources.t = frame.t();
  if (estimator_) sources.estimated = [&] { return estimator_->estimate(view); };
  const FrameGaze gaze = gaze_.for_image(view.cols, view.rows, sources);
  FrameRef ref;
  ref.frame = frame.frame();
  ref.network = frame.overtake() ? NetworkKind::overtake : NetworkKind::follow;
  const PreparedFrames one = PreparedFrames::single(predictor_->info().input, view, gaze, ref);
  const std::size_t index = 0;
  predictor_->predict_prepared(one, {&index, 1}, {&last_, 1});
  return last_.mc_passes > 0 ? last_.mc_mean : last_.deterministic;
}

std::unique_ptr<ModelPolicy> load_model_policy(const std::filesystem::path& model,
                                               const std::filesystem::path& gaze_model, int threads) {
  PredictionSettings ps;
  ps.mc_passes = 0;
  ps.threads = threads;
  ps.batch = 1;
  auto predictor = load_predictor(model, ps);
  std::unique_ptr<nn::GazeEstimator> estimator;
  if (predictor->gaze_variant() == nn::DropoutVariant::estimated)
    estimator = std::make_unique<nn::GazeEstimator>(gaze_model, 1, 1);
  return std::make_unique<ModelPolicy>(std::move(predictor), std::move(estimator));
}

}  // namespace gd::app
