#include "core/infer/drive_predictions.hpp"

namespace gd {

std::vector<FramePrediction> drive_predictions(const Drive& drive, const Segments& segments, Predictor& predictor,
                                               const DrivePredictionKey& key, std::span<const long> frames,
                                               bool write_cache, Problems& problems, const std::atomic<bool>* cancel) {
  const std::string cache_key = key.cache_key(predictor);
  std::vector<FramePrediction> all = load_prediction_cache(drive.path(), cache_key, drive.frame_count());
  std::vector<long> missing;
  for (long f : frames)
    if (f >= 0 && f < drive.frame_count() && !all[static_cast<std::size_t>(f)].known()) missing.push_back(f);
  if (missing.empty()) return all;
  std::vector<FramePrediction> got = predictor.predict_frames(drive, segments, missing, problems, cancel);
  for (std::size_t i = 0; i < missing.size(); ++i) all[static_cast<std::size_t>(missing[i])] = got[i];
  if (write_cache && !(cancel && *cancel)) {
    std::string note;
    if (!save_prediction_cache(drive.path(), cache_key, all, &note))
      problems.warning(drive.path().string(), 0, "", note);
  }
  return all;
}

}  // namespace gd
