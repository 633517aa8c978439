// Helpers for the NN tests: seeded random fills, normalised MSE, a check_tensor that prints the first
// values and the max abs difference (llm.c's test style), and a double-precision reference PilotNet
// built from core/nn/reference for finite differences.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/nn/gaze_net.hpp"
#include "core/nn/pilotnet.hpp"

namespace gd::nn::test {

std::vector<float> random_vector(std::size_t n, std::uint64_t seed, float lo = -1.0f, float hi = 1.0f);
std::vector<double> to_double(const float* v, std::size_t n);
inline std::vector<double> to_double(const std::vector<float>& v) { return to_double(v.data(), v.size()); }

// sum (a - b)^2 / max(sum b^2, tiny)
double nmse(const float* a, const double* b, std::size_t n);
double nmse(const float* a, const float* b, std::size_t n);
double max_abs_diff(const float* a, const float* b, std::size_t n);

// Prints "name: first values got/want, max abs diff" and returns the max abs difference.
double check_tensor(const std::string& name, const float* got, const float* want, std::size_t n, int show = 5);

// A smooth random gaze map (one or two Gaussian blobs, sum 1), CV_32F h x w.
cv::Mat random_gaze_map(int h, int w, std::uint64_t seed);

// A gaze network small enough for fast tests (the smallest legal size, 32 x 64).
inline double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

inline GazeNetConfig tiny_gaze_config() {
  GazeNetConfig c;
  c.height = 32;
  c.width = 64;
  c.widths = {3, 4, 5, 6, 7};
  c.disc_widths = {3, 4, 5};
  return c;
}

// PilotNet in double from core/nn/reference, with frozen dropout multipliers (mask or K) per layer.
// Activations of the base parameters are cached so that a perturbation of layer l recomputes from l.
class ReferencePilotNet {
 public:
  // Copies the parameters of `net` (by the arena's names) into doubles.
  ReferencePilotNet(const PilotNet& net, std::vector<double> images, int batch, std::vector<double> m1,
                    std::vector<double> m2);
  std::vector<std::vector<double>>& params() { return params_; }  // in arena order
  // Runs from stage `from` (0 = conv1; the index of the layer whose parameter changed: conv1..conv5 =
  // 0..4, fc1..fc4 = 5..8) and returns y (N). Records the sign pattern of every ReLU input.
  const std::vector<double>& forward(int from = 0);
  // A hash of which ReLU inputs were > 0 in the last forward (detects kinks crossed by a perturbation).
  std::uint64_t relu_pattern() const { return pattern_; }
  void cache_base();  // forward(0) and keep the activations as the base for later forward(from)

 private:
  int batch_;
  std::vector<std::vector<double>> params_;
  std::vector<double> images_, m1_, m2_;
  std::vector<std::vector<double>> acts_, base_acts_;  // input of stage s
  std::vector<std::uint64_t> stage_pattern_, base_pattern_;
  std::uint64_t pattern_ = 0;
  bool have_base_ = false;
};

}  // namespace gd::nn::test
