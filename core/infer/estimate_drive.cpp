#include "core/infer/estimate_drive.hpp"

namespace gd {

EstimatedGazeMaps estimate_drive_gaze(const Drive& drive, nn::GazeEstimator& estimator, Problems& problems,
                                      const std::function<void(long)>& progress, const std::atomic<bool>* cancel,
                                      int batch) {
  const nn::GazeNetConfig& c = estimator.info().config;
  EstimatedGazeMaps out(estimator.identity(), std::filesystem::path(estimator.path()).filename().string(), drive,
                        c.width, c.height);
  if (!drive.has_images()) return out;
  std::vector<cv::Mat> frames, maps;
  std::vector<long> index;
  const long n = drive.frame_count();
  for (long at = 0; at < n; at += batch) {
    if (cancel && *cancel) return out;
    frames.clear();
    index.clear();
    for (long f = at; f < std::min(n, at + batch); ++f) {
      try {
        frames.push_back(*drive.image(f));
        index.push_back(f);
      } catch (const InputError& e) {
        for (Problem p : e.problems().items()) {
          p.severity = Severity::warning;
          p.message += " (no estimated map for this frame)";
          problems.add(p);
        }
      }
    }
    estimator.estimate(frames, maps);
    for (std::size_t i = 0; i < index.size(); ++i) out.set(index[i], maps[i]);
    if (progress) progress(std::min(n, at + batch));
  }
  return out;
}

}  // namespace gd
