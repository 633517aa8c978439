// Runs a gaze model over every frame of a drive (`gazedrop gaze estimate`): decodes each frame once, runs
// the generator in batches and returns the maps ready for the drive's cache (gaze_cache.hpp). Frames that
// cannot be decoded get no map and are reported.
#pragma once
#include <atomic>
#include <functional>

#include "core/drive/drive.hpp"
#include "core/gaze/gaze_cache.hpp"
#include "core/nn/gaze_model.hpp"
#include "core/util/problem.hpp"

namespace gd {

// progress(done frames of this drive); cancel: stops after the current batch (the maps are then
// incomplete: check cancel before caching them).
EstimatedGazeMaps estimate_drive_gaze(const Drive& drive, nn::GazeEstimator& estimator, Problems& problems,
                                      const std::function<void(long)>& progress = nullptr,
                                      const std::atomic<bool>* cancel = nullptr, int batch = 16);

}  // namespace gd
