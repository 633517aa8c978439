#include "tests/nn/nn_test_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/nn/reference/reference_layers.hpp"

namespace gd::nn::test {

std::vector<float> random_vector(std::size_t n, std::uint64_t seed, float lo, float hi) {
  std::mt19937_64 rng(seed);
  std::vector<float> v(n);
  for (auto& x : v) x = lo + (hi - lo) * static_cast<float>(static_cast<double>(rng() >> 11) * 0x1.0p-53);
  return v;
}

std::vector<double> to_double(const float* v, std::size_t n) { return std::vector<double>(v, v + n); }

double nmse(const float* a, const double* b, std::size_t n) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < n; ++i) {
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return num / std::max(den, 1e-300);
}

double nmse(const float* a, const float* b, std::size_t n) {
  std::vector<double> bd(b, b + n);
  return nmse(a, bd.data(), n);
}

double max_abs_diff(const float* a, const float* b, std::size_t n) {
  double m = 0;
  for (std::size_t i = 0; i < n; ++i) m = std::max(m, std::abs(static_cast<double>(a[i]) - b[i]));
  return m;
}

double check_tensor(const std::string& name, const float* got, const float* want, std::size_t n, int show) {
  double m = max_abs_diff(got, want, n);
  std::printf("%-28s n=%-7zu max abs diff %.3g  first:", name.c_str(), n, m);
  for (std::size_t i = 0; i < n && i < static_cast<std::size_t>(show); ++i) std::printf(" %.6g/%.6g", got[i], want[i]);
  std::printf("\n");
  return m;
}

cv::Mat random_gaze_map(int h, int w, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  cv::Mat m(h, w, CV_32F, cv::Scalar(0));
  int blobs = 1 + static_cast<int>(rng() % 2);
  for (int b = 0; b < blobs; ++b) {
    double cx = u(rng) * w, cy = u(rng) * h, s = (0.05 + 0.1 * u(rng)) * w;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        m.at<float>(y, x) += static_cast<float>(std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * s * s)));
  }
  m /= cv::sum(m)[0];
  return m;
}

namespace {
struct ConvSpec {
  int cin, h, w, cout, k, s;
};
constexpr ConvSpec conv_specs[5] = {{.cin = 1, .h = 66, .w = 200, .cout = 24, .k = 5, .s = 2},
                                    {.cin = 24, .h = 31, .w = 98, .cout = 36, .k = 5, .s = 2},
                                    {.cin = 36, .h = 14, .w = 47, .cout = 48, .k = 5, .s = 2},
                                    {.cin = 48, .h = 5, .w = 22, .cout = 64, .k = 3, .s = 1},
                                    {.cin = 64, .h = 3, .w = 20, .cout = 64, .k = 3, .s = 1}};
constexpr int dense_specs[4][2] = {{1152, 100}, {100, 50}, {50, 10}, {10, 1}};

std::uint64_t mix_pattern(std::uint64_t h, const std::vector<double>& pre) {
  for (std::size_t i = 0; i < pre.size(); ++i)
    if (pre[i] > 0) h = (h ^ (i * 0x9E3779B97F4A7C15ull + 1)) * 0x100000001B3ull;
  return h;
}
}  // namespace

ReferencePilotNet::ReferencePilotNet(const PilotNet& net, std::vector<double> images, int batch, std::vector<double> m1,
                                     std::vector<double> m2)
    : batch_(batch), images_(std::move(images)), m1_(std::move(m1)), m2_(std::move(m2)) {
  const ParameterArena& a = net.parameters();
  for (std::size_t i = 0; i < a.entries().size(); ++i)
    params_.push_back(to_double(a.value({static_cast<int>(i)}), a.entries()[i].count));
  acts_.resize(10);
  stage_pattern_.assign(10, 0);
}

void ReferencePilotNet::cache_base() {
  have_base_ = false;
  forward(0);
  base_acts_ = acts_;
  base_pattern_ = stage_pattern_;
  have_base_ = true;
}

const std::vector<double>& ReferencePilotNet::forward(int from) {
  using namespace reference;
  const int n = batch_;
  if (from == 0 || !have_base_) {
    from = 0;
    acts_[0] = images_;
  } else {
    for (int s = 0; s <= from; ++s) acts_[static_cast<std::size_t>(s)] = base_acts_[static_cast<std::size_t>(s)];
    stage_pattern_ = base_pattern_;
  }
  for (int s = from; s < 9; ++s) {
    const auto& x = acts_[static_cast<std::size_t>(s)];
    const auto& w = params_[static_cast<std::size_t>(2 * s)];
    const auto& b = params_[static_cast<std::size_t>(2 * s + 1)];
    std::vector<double> y;
    if (s < 5) {
      const ConvSpec& c = conv_specs[s];
      const int oh = (c.h - c.k) / c.s + 1, ow = (c.w - c.k) / c.s + 1;
      y.resize(static_cast<std::size_t>(n) * c.cout * oh * ow);
      conv2d_forward(x.data(), n, c.cin, c.h, c.w, w.data(), b.data(), c.cout, c.k, c.s, y.data());
    } else {
      const int in = dense_specs[s - 5][0], out = dense_specs[s - 5][1];
      y.resize(static_cast<std::size_t>(n) * out);
      dense_forward(x.data(), n, in, w.data(), b.data(), out, y.data());
    }
    if (s == 8) {
      acts_[9] = y;
      break;
    }
    stage_pattern_[static_cast<std::size_t>(s)] = mix_pattern(0, y);
    relu_forward(y.data(), y.size(), y.data());
    if (s == 0 || s == 1) {
      const ConvSpec& c = conv_specs[s + 1];
      std::vector<double> d(y.size());
      dropout_apply(y.data(), n, c.cin, c.h * c.w, s == 0 ? m1_.data() : m2_.data(), d.data());
      y = std::move(d);
    }
    acts_[static_cast<std::size_t>(s + 1)] = std::move(y);
  }
  pattern_ = 0;
  for (auto p : stage_pattern_) pattern_ = (pattern_ ^ p) * 0x100000001B3ull;
  return acts_[9];
}

}  // namespace gd::nn::test
