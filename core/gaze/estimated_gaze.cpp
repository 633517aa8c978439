#include "core/gaze/estimated_gaze.hpp"

namespace gd {

std::unique_ptr<EstimatedGazeSource> open_estimated_gaze(const Drive& drive,
                                                         const std::optional<std::filesystem::path>& gaze_model) {
  (void)drive;  // the cache reader (issue 9) looks in drive.path() / ".gazedrop"
  if (gaze_model)
    return std::make_unique<NoEstimatedGaze>("the gaze network comes in a later issue: " + gaze_model->string() +
                                             " cannot be used yet, and no estimated maps are cached");
  return std::make_unique<NoEstimatedGaze>(
      "no estimated gaze maps: the gaze network and its cache come in a later issue");
}

}  // namespace gd
