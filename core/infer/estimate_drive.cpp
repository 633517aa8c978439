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
  // A batch's frames decode in parallel on the estimator's threads (idle until the batch runs); a
  // video decodes in order on one, since its decoder steps from frame to frame.
  nn::ThreadPool& pool = estimator.pool();
  std::vector<std::shared_ptr<const cv::Mat>> decoded;
  std::vector<Problems> failed;
  for (long at = 0; at < n; at += batch) {
    if (cancel && *cancel) return out;
    const int count = static_cast<int>(std::min<long>(batch, n - at));
    decoded.assign(static_cast<std::size_t>(count), nullptr);
    failed.assign(static_cast<std::size_t>(count), Problems());
    auto decode = [&](int i, int) {
      try {
        decoded[static_cast<std::size_t>(i)] = drive.image(at + i);
      } catch (const InputError& e) {
        failed[static_cast<std::size_t>(i)] = e.problems();
      }
    };
    if (drive.is_video())
      for (int i = 0; i < count; ++i) decode(i, 0);
    else
      pool.run(count, decode);
    frames.clear();
    index.clear();
    for (int i = 0; i < count; ++i) {
      if (decoded[static_cast<std::size_t>(i)]) {
        frames.push_back(*decoded[static_cast<std::size_t>(i)]);
        index.push_back(at + i);
        continue;
      }
      for (Problem p : failed[static_cast<std::size_t>(i)].items()) {
        p.severity = Severity::warning;
        p.message += " (no estimated map for this frame)";
        problems.add(p);
      }
    }
    estimator.estimate(frames, maps);
    for (std::size_t i = 0; i < index.size(); ++i) out.set(index[i], maps[i]);
    if (progress) progress(std::min(n, at + batch));
  }
  return out;
}

}  // namespace gd
