#include "core/nn/modulated_dropout.hpp"

#include <algorithm>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "core/nn/check.hpp"

namespace gd::nn {

void keep_map_from_gaze(const cv::Mat& gaze, float dp, int height, int width, float* keep) {
  GD_CHECK(!gaze.empty() && gaze.type() == CV_32FC1, "gaze map must be a non-empty CV_32FC1 Mat");
  GD_CHECK(dp >= 0.0f && dp <= 1.0f, "dp must be in [0, 1]");
  // Resize straight into the caller's buffer (cv::resize keeps a destination of the right size/type).
  cv::Mat resized(height, width, CV_32FC1, keep);
  cv::resize(gaze, resized, resized.size(), 0, 0, cv::INTER_LINEAR);
  GD_CHECK(resized.data == reinterpret_cast<uchar*>(keep), "cv::resize reallocated the keep map");
  const std::size_t count = static_cast<std::size_t>(height) * width;
  float lo = keep[0], hi = keep[0];
  for (std::size_t i = 1; i < count; ++i) {
    lo = std::min(lo, keep[i]);
    hi = std::max(hi, keep[i]);
  }
  const float scale = dp / (hi - lo + 1e-8f);
  for (std::size_t i = 0; i < count; ++i) keep[i] = (1.0f - dp) + (keep[i] - lo) * scale;
}

void constant_keep_map(float dp, int height, int width, float* keep) {
  std::fill(keep, keep + static_cast<std::size_t>(height) * width, 1.0f - dp);
}

void dropout_uniforms(std::uint64_t seed, std::uint32_t stream, std::uint32_t pass, std::uint32_t sample, int count,
                      float* u) {
  const PhiloxKey key = philox_key(seed);
  for (int p = 0; p < count; p += 4) {
    PhiloxCounter r = philox4x32_10({static_cast<std::uint32_t>(p / 4), sample, pass, stream}, key);
    for (int j = 0; j < 4 && p + j < count; ++j) u[p + j] = uniform01(r[static_cast<std::size_t>(j)]);
  }
}

// The binary mask of one row straight from the generator (no U buffer): m[p] = K[p] > U[p], U as
// dropout_uniforms draws it.
static void draw_mask(const float* k, int count, std::uint64_t seed, std::uint32_t stream, std::uint32_t pass,
                      std::uint32_t sample, float* m) {
  const PhiloxKey key = philox_key(seed);
  int p = 0;
  for (; p + 64 <= count; p += 64) {
    std::uint32_t r[4][16];
    philox4x32_10_x16({static_cast<std::uint32_t>(p / 4), sample, pass, stream}, key, r);
    float u[64];  // pixel 4l + j takes word j of lane l
    for (int j = 0; j < 4; ++j)
      for (int l = 0; l < 16; ++l) u[4 * l + j] = uniform01(r[j][l]);
    for (int i = 0; i < 64; ++i) m[p + i] = k[p + i] > u[i] ? 1.0f : 0.0f;
  }
  for (; p < count; p += 4) {
    PhiloxCounter r = philox4x32_10({static_cast<std::uint32_t>(p / 4), sample, pass, stream}, key);
    for (int j = 0; j < 4 && p + j < count; ++j)
      m[p + j] = k[p + j] > uniform01(r[static_cast<std::size_t>(j)]) ? 1.0f : 0.0f;
  }
}

Tensor ModulatedDropout::frozen_mask(Shape mask_shape) {
  GD_CHECK(mask_shape.c == 1, "a dropout mask has one channel");
  Tensor t = multiplier_.tensor(mask_shape);
  multiplier_view_ = t;
  if (rates_.size() < static_cast<std::size_t>(mask_shape.n)) rates_.resize(static_cast<std::size_t>(mask_shape.n));
  return t;
}

void ModulatedDropout::forward(ConstTensor in, ConstTensor keep, Tensor out, const DropoutControl& control,
                               ThreadPool& pool) {
  const int n = in.shape.n;
  if (rows_.size() < static_cast<std::size_t>(n)) rows_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    rows_[static_cast<std::size_t>(i)] = {i, i, control.pass,
                                          control.sample_ids ? control.sample_ids[i] : static_cast<std::uint32_t>(i)};
  forward_rows(in, keep, {rows_.data(), static_cast<std::size_t>(n)}, out, control.mode, control.seed, pool);
}

void ModulatedDropout::prepare_rows(int n, int h, int w, DropoutMode mode) {
  const Shape mask_shape{n, 1, h, w};
  if (mode == DropoutMode::frozen) {
    GD_CHECK(multiplier_view_.shape == mask_shape, "frozen dropout needs a mask of shape (N,1,H,W)");
    return;
  }
  multiplier_view_ = multiplier_.tensor(mask_shape);
  if (rates_.size() < static_cast<std::size_t>(n)) rates_.resize(static_cast<std::size_t>(n));
}

void ModulatedDropout::draw_row(int r, const DropoutRow& row, ConstTensor keep, DropoutMode mode, std::uint64_t seed) {
  GD_CHECK(row.keep >= 0 && row.keep < keep.shape.n, "dropout row index");
  const int hw = keep.shape.h * keep.shape.w;
  const float* k = keep.sample(row.keep);
  float* m = multiplier_view_.sample(r);
  if (mode == DropoutMode::train || mode == DropoutMode::mc)
    draw_mask(k, hw, seed, stream_, row.pass, row.sample, m);
  else if (mode == DropoutMode::deterministic)
    std::memcpy(m, k, sizeof(float) * static_cast<std::size_t>(hw));
  // In 8 partial double sums (lane l sums the pixels p = l mod 8 in order): one long chain of
  // dependent adds cost more than the mask itself. Written as blocks of 8 so that it vectorises.
  double ks[8] = {}, ms[8] = {};
  int p = 0;
  for (; p + 8 <= hw; p += 8)
    for (int l = 0; l < 8; ++l) {
      ks[l] += k[p + l];
      ms[l] += m[p + l];
    }
  for (int l = 0; p < hw; ++p, ++l) {
    ks[l] += k[p];
    ms[l] += m[p];
  }
  double ksum = 0, msum = 0;
  for (int l = 0; l < 8; ++l) {
    ksum += ks[l];
    msum += ms[l];
  }
  DropRate& rate = rates_[static_cast<std::size_t>(r)];
  rate.expected = static_cast<float>(1.0 - ksum / hw);
  rate.realised = mode == DropoutMode::deterministic ? rate.expected : static_cast<float>(1.0 - msum / hw);
}

void ModulatedDropout::draw_rows(ConstTensor keep, std::span<const DropoutRow> rows, DropoutMode mode,
                                 std::uint64_t seed, ThreadPool& pool) {
  GD_CHECK(keep.shape.c == 1, "keep map shape (N,1,H,W)");
  const int n = static_cast<int>(rows.size());
  prepare_rows(n, keep.shape.h, keep.shape.w, mode);
  pool.parallel_for(n, 1, [&](int begin, int end, int) {
    for (int r = begin; r < end; ++r) draw_row(r, rows[static_cast<std::size_t>(r)], keep, mode, seed);
  });
}

void ModulatedDropout::forward_rows(ConstTensor in, ConstTensor keep, std::span<const DropoutRow> rows, Tensor out,
                                    DropoutMode mode, std::uint64_t seed, ThreadPool& pool) {
  const int n = static_cast<int>(rows.size());
  const Shape fs = in.shape;
  GD_CHECK(keep.shape.c == 1 && keep.shape.h == fs.h && keep.shape.w == fs.w, "keep map shape (N,1,H,W)");
  GD_CHECK(out.shape == fs.with_n(n), "dropout output shape");
  prepare_rows(n, fs.h, fs.w, mode);
  const int hw = fs.h * fs.w;
  pool.parallel_for(n, 1, [&](int begin, int end, int) {
    for (int r = begin; r < end; ++r) {
      const DropoutRow& row = rows[static_cast<std::size_t>(r)];
      GD_CHECK(row.input >= 0 && row.input < fs.n, "dropout row index");
      draw_row(r, row, keep, mode, seed);
      const float* m = multiplier_view_.sample(r);
      const float* x = in.sample(row.input);
      float* y = out.sample(r);
      for (int c = 0; c < fs.c; ++c) {
        const float* xc = x + static_cast<std::size_t>(c) * hw;
        float* yc = y + static_cast<std::size_t>(c) * hw;
        for (int p = 0; p < hw; ++p) yc[p] = xc[p] * m[p];
      }
    }
  });
}

void ModulatedDropout::backward(ConstTensor dout, Tensor din, ThreadPool& pool) const {
  backward_masked(dout, nullptr, din, pool);
}

void ModulatedDropout::backward_through_relu(ConstTensor dout, ConstTensor relu_out, Tensor din,
                                             ThreadPool& pool) const {
  GD_CHECK(relu_out.shape == dout.shape, "dropout gradient shape");
  backward_masked(dout, &relu_out, din, pool);
}

void ModulatedDropout::backward_masked(ConstTensor dout, const ConstTensor* relu_out, Tensor din,
                                       ThreadPool& pool) const {
  if (din.empty()) return;
  const Shape fs = dout.shape;
  GD_CHECK(din.shape == fs, "dropout gradient shape");
  GD_CHECK(multiplier_view_.shape == (Shape{fs.n, 1, fs.h, fs.w}), "dropout backward without a matching forward");
  const int hw = fs.h * fs.w;
  pool.parallel_for(fs.n, 1, [&](int begin, int end, int) {
    for (int r = begin; r < end; ++r) {
      const float* m = multiplier_view_.sample(r);
      for (int c = 0; c < fs.c; ++c) {
        const std::size_t off = static_cast<std::size_t>(c) * hw;
        const float* g = dout.sample(r) + off;
        float* d = din.sample(r) + off;
        if (relu_out) {  // the two loops apart, so that each vectorises
          const float* a = relu_out->sample(r) + off;
          for (int p = 0; p < hw; ++p) d[p] = a[p] > 0.0f ? g[p] * m[p] : 0.0f;
        } else {
          for (int p = 0; p < hw; ++p) d[p] = g[p] * m[p];
        }
      }
    }
  });
}

void ModulatedDropout::configure(ConstTensor keep, const DropoutControl& control) {
  configured_keep_ = keep;
  configured_control_ = control;
}

void ModulatedDropout::forward(ConstTensor in, Tensor out, ThreadPool& pool) {
  GD_CHECK(!configured_keep_.empty(), "dropout forward(in, out) before configure()");
  forward(in, configured_keep_, out, configured_control_, pool);
}

void ModulatedDropout::backward(ConstTensor, ConstTensor, ConstTensor dout, Tensor din, ThreadPool& pool) {
  backward(dout, din, pool);
}

}  // namespace gd::nn
