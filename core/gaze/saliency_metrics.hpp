// Saliency metrics of the MIT saliency benchmark (Bylinskii et al., "What do different evaluation
// metrics tell us about saliency models?", TPAMI 2018; github.com/cvzoya/saliency, code_forMetrics):
// KL, CC, NSS, SIM and AUC-Judd between an estimated gaze map P and the real one Q (docs/method.md,
// docs/saliency-metrics.md).
//
// Conventions, shared by every function here:
// - Maps are single-channel cv::Mat of any depth (8U, 16U, 32F, 64F), any size, non-negative and finite.
//   They are converted to double; all arithmetic is in double.
// - P is resized to Q's size bilinearly with half-pixel centres (the rule of cv::resize INTER_LINEAR and
//   torch's interpolate(align_corners=False)), in double, before anything else (as the MIT code's imresize).
// - Each metric is invariant to the scale of its maps, so 8- and 16-bit PNGs give the same values.
// - eps = 2.2204e-16 (MATLAB's eps as the MIT code uses it).
//
// The definitions (Q real, P estimated, i over pixels, N pixels):
//   KL  = sum_i Q_i log(eps + Q_i / (P_i + eps)), each map first divided by its sum when the sum is > 0.
//   CC  = Pearson correlation of P and Q.
//   NSS = mean over the fixated pixels of (P - mean P) / std P, std with N - 1.
//   SIM = sum_i min(P'_i, Q'_i), P' = (P - min P) / (max P - min P) then divided by its sum (Q' alike).
//   AUC-Judd: the MIT AUC_Judd.m without its random jitter (so results repeat): thresholds are P's values
//     at the fixated pixels in descending order; for the k-th threshold t, tp = k / Nf and
//     fp = (#{i: P_i >= t} - k) / (N - Nf); the area under (0,0), (fp_k, tp_k)..., (1,1) by trapezoids.
//     (The ranking is computed on P directly: the MIT min-max normalisation does not change it.)
//
// Fixations (NSS, AUC-Judd): normalised points (x, y) in [0,1], origin top-left, become pixel indices of
// Q's grid as column = floor(x * W), row = floor(y * H), clamped to W-1 / H-1 so that x = 1 or y = 1 falls
// in the last column / row (pixel c covers [c, c+1) of W; its centre is c + 0.5, as in gaze_map.hpp).
// As in the MIT code (a binary fixation map), several points in one pixel count as one fixated pixel.
// Points outside [0,1] are skipped and counted, with a warning.
//
// Edge cases (values and warnings; warnings are returned as data, nothing is printed):
//   empty map (all zeros)  KL: left unnormalised, as the MIT code does: Q empty gives KL = 0, P empty gives
//                          sum Q log(eps + Q/eps) (about 36 - H(Q)); warning empty_map.
//                          CC, NSS, AUC: it is also constant (below). SIM: it stays zero, so SIM = 0.
//   constant map (c > 0)   CC = 0 (Pearson is 0/0) and NSS = 0 (std 0) with warning constant_map;
//                          AUC-Judd = 0.5 (every pixel ties: chance) with warning constant_map; the MIT
//                          code gives NaN for these. SIM: min-max is 0/0 (NaN in the MIT code); the map is
//                          taken as the uniform distribution 1/N, with warning constant_map. KL: normal
//                          (a constant map sums to 1 as the uniform distribution).
//   identical maps         KL = 0 up to about N * eps, CC = 1, SIM = 1.
//   disjoint maps          KL large (about log(1/eps) = 36 per unit mass), CC < 0, SIM = 0.
//   different sizes        P is resized to Q's size (above); a much larger P is not low-pass filtered.
//   no fixated pixel       NSS and AUC-Judd are not available, warning no_fixations.
//   every pixel fixated    AUC-Judd is not available (no negatives), warning every_pixel_fixated.
//   NaN, inf or < 0 value, a map with no pixels or more than one channel: refused with InputError naming
//                          the map ("real map", "estimated map", ...) and the first bad pixel.
#pragma once
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/gaze/gaze_map.hpp"

namespace gd {

constexpr double saliency_eps = 2.2204e-16;

enum class SaliencyIssue { empty_map, constant_map, no_fixations, fixations_outside, every_pixel_fixated };
const char* to_string(SaliencyIssue issue);

struct SaliencyWarning {
  SaliencyIssue issue;
  std::string message;  // e.g. "estimated map is constant: CC is undefined, reported as 0"
};

// A metric's value, or none when it cannot exist (NSS without fixations), with the warnings that explain it.
struct MetricResult {
  std::optional<double> value;
  std::vector<SaliencyWarning> warnings;
};

// A map validated, converted to double, resized and divided by its sum (when > 0) once, so that several
// metrics and several comparisons share that work. Every metric here is scale invariant, so they all run
// on this normalised map. assign() reuses the buffer when the size does not change (no allocation).
class SaliencyMap {
 public:
  SaliencyMap() = default;
  // `role` names the map in messages ("real map"). An empty `size` keeps the map's own size.
  SaliencyMap(const cv::Mat& map, std::string role, cv::Size size = {}) { assign(map, std::move(role), size); }
  void assign(const cv::Mat& map, std::string role, cv::Size size = {});

  int width() const { return data_.cols; }
  int height() const { return data_.rows; }
  cv::Size size() const { return data_.size(); }
  long pixels() const { return static_cast<long>(data_.total()); }
  const double* data() const { return data_.ptr<double>(); }
  const cv::Mat& mat() const { return data_; }  // CV_64F, continuous
  const std::string& role() const { return role_; }
  bool all_zero() const { return all_zero_; }
  bool constant() const { return constant_; }  // max == min (an all-zero map is constant too)
  double min() const { return min_; }
  double max() const { return max_; }
  double mean() const { return mean_; }
  double centred_sum_squares() const { return centred_ss_; }  // sum (v - mean)^2, of the normalised map

 private:
  std::string role_;
  cv::Mat data_, staging_;
  bool all_zero_ = true, constant_ = true;
  double min_ = 0, max_ = 0, mean_ = 0, centred_ss_ = 0;
};

// Fixated pixels of a width x height grid (see the rounding rule above).
struct FixationMap {
  int width = 0, height = 0;
  std::vector<int> pixels;  // unique row-major indices row * width + column, ascending
  long points = 0;          // points given
  long outside = 0;         // of which outside [0,1], skipped
};

struct NormalisedPoint {
  double x = 0, y = 0;  // [0,1] of the map, origin top-left
};

// Throws InputError for a NaN or infinite coordinate.
FixationMap fixation_map(const std::vector<NormalisedPoint>& points, int width, int height);
FixationMap fixation_map(const std::vector<GazePoint>& points, int width, int height);

// The metrics on prepared maps. `estimated` must have `real`'s size (prepare it with real.size()), and the
// fixations `real`'s grid; a mismatch is a programmer error (std::invalid_argument).
MetricResult kl_divergence(const SaliencyMap& real, const SaliencyMap& estimated);
MetricResult correlation_coefficient(const SaliencyMap& real, const SaliencyMap& estimated);
MetricResult similarity(const SaliencyMap& real, const SaliencyMap& estimated);
MetricResult normalized_scanpath_saliency(const SaliencyMap& estimated, const FixationMap& fixations);
MetricResult auc_judd(const SaliencyMap& estimated, const FixationMap& fixations);

// The same on plain maps (P is resized to Q's size). Throw InputError for a refused map.
MetricResult kl_divergence(const cv::Mat& real, const cv::Mat& estimated);
MetricResult correlation_coefficient(const cv::Mat& real, const cv::Mat& estimated);
MetricResult similarity(const cv::Mat& real, const cv::Mat& estimated);
// Fixations on `real_size` (Q's grid; P is resized to it).
MetricResult normalized_scanpath_saliency(const cv::Mat& estimated, cv::Size real_size, const FixationMap& fixations);
MetricResult auc_judd(const cv::Mat& estimated, cv::Size real_size, const FixationMap& fixations);

struct SaliencyScores {
  MetricResult kl, cc, nss, sim, auc_judd;
  cv::Size size;            // Q's size, at which everything was compared
  long fixated_pixels = 0;  // 0 when no fixations were given
};

// All five metrics; NSS and AUC-Judd are not available when `fixations` is null. `fixations` must be on
// real's grid (fixation_map(points, real.cols, real.rows)). The names appear in the maps' messages.
SaliencyScores saliency_scores(const cv::Mat& real, const cv::Mat& estimated, const FixationMap* fixations,
                               const std::string& real_name = "real map",
                               const std::string& estimated_name = "estimated map");

// Bilinear resize in double with half-pixel centres (cv::resize INTER_LINEAR's rule): src single-channel
// of any depth, dst CV_64F of width x height (reallocated only when its size or type differs).
void resize_bilinear(const cv::Mat& src, cv::Mat& dst, int width, int height);

}  // namespace gd
