// The source of the map G that modulates dropout (DESIGN.md section 2): uniform (a constant),
// real (the recorded gaze), estimated (the gaze network's output), blob (a centre Gaussian).
// Every map comes out through the same crop as the image (input_spec.hpp).
#pragma once
#include <functional>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "core/drive/drive.hpp"
#include "core/gaze/gaze_map.hpp"
#include "core/train/input_spec.hpp"

namespace gd {

enum class GazeVariant { uniform, real, estimated, blob };
const char* to_string(GazeVariant v);
std::optional<GazeVariant> gaze_variant_from_string(const std::string& s);
// The paper's defaults: 0.7 for the gaze variants and the blob, 0.1 for uniform dropout.
double default_dp(GazeVariant v);

struct FrameGaze {
  cv::Mat map;            // CV_32F map_height x map_width, through the crop; empty = constant G
  bool fallback = false;  // real/estimated without data for this frame: the centre blob stands in
};

// Estimated maps of a drive's frame at full-frame coverage (CV_32F, any size); empty when absent.
using EstimatedMapFn = std::function<cv::Mat(const Drive&, long frame)>;

class GazeProvider {
 public:
  GazeProvider(GazeVariant variant, InputSpec spec, GazeMapSettings settings = {},
               EstimatedMapFn estimated = nullptr);
  GazeVariant variant() const { return variant_; }
  // Throws InputError for the estimated variant when no estimated source was given.
  FrameGaze for_frame(const Drive& drive, long frame) const;

 private:
  GazeVariant variant_;
  InputSpec spec_;
  GazeMapSettings settings_;
  EstimatedMapFn estimated_;
};

// Full-frame maps are made at this width (height by the frame's aspect), then cropped.
constexpr int kGazeWorkWidth = 200;

}  // namespace gd
