// Reading the inputs of `gazedrop gaze compare`: saliency-map PNGs (raw values, not normalised) and
// CSV files of fixation points. Both refuse bad input with InputError naming file, line and field.
#pragma once
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

#include "core/gaze/saliency_metrics.hpp"

namespace gd {

// An 8- or 16-bit, gray or colour image (PNG; any format OpenCV decodes), read as one gray channel at its
// own size, as CV_64F with the file's raw values (the metrics are scale invariant).
cv::Mat read_saliency_map_image(const std::filesystem::path& path);

// Fixation points as normalised x,y in [0,1], origin top-left. Two layouts:
//   without a header: every row is exactly `x,y`;
//   with a header (the first row's first field is not a number): it names columns `x` and `y` (others
//   are ignored, so a drive's gaze.csv works), and when it has a `valid` column, rows with valid = 0 are
//   skipped.
// Blank lines are skipped. Every bad field (not a number, NaN, outside [0,1], missing) is an error, and
// so is a file without any point; all errors are thrown together.
std::vector<NormalisedPoint> read_fixation_points_csv(const std::filesystem::path& path);

}  // namespace gd
