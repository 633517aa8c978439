#include "core/nn/gaze_activations.hpp"

#include <algorithm>
#include <cmath>

#include "core/nn/check.hpp"

namespace gd::nn {

namespace {

// fn(x, count, y) over the batch in fixed blocks of samples.
template <class F>
void elementwise(ConstTensor in, Tensor out, ThreadPool& pool, F&& fn) {
  GD_CHECK(out.shape == in.shape, "activation output shape");
  const std::size_t per = in.shape.sample_size();
  pool.parallel_for(in.shape.n, rows_grain(per), [&](int begin, int end, int) {
    fn(in.sample(begin), per * static_cast<std::size_t>(end - begin), out.sample(begin));
  });
}

// fn(y, dy, count, dx) over the batch.
template <class F>
void elementwise_backward(ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool, F&& fn) {
  GD_CHECK(dout.shape == out.shape && din.shape == out.shape, "activation gradient shape");
  const std::size_t per = out.shape.sample_size();
  pool.parallel_for(out.shape.n, rows_grain(per), [&](int begin, int end, int) {
    fn(out.sample(begin), dout.sample(begin), per * static_cast<std::size_t>(end - begin), din.sample(begin));
  });
}

}  // namespace

LeakyReLU::LeakyReLU(float slope) : slope_(slope) {
  GD_CHECK(slope > 0.0f && slope < 1.0f, "leaky_relu slope in (0,1)");
}

void LeakyReLU::forward(ConstTensor in, Tensor out, ThreadPool& pool) {
  const float a = slope_;
  elementwise(in, out, pool, [a](const float* x, std::size_t n, float* y) {
    // The slope in a local, and ivdep (element i is read and written at i alone, also in place): the
    // loop vectorizes to a compare and a blend. A load of the captured slope per element kept it
    // scalar, with a branch on each sign.
    const float slope = a;
#pragma GCC ivdep
    for (std::size_t i = 0; i < n; ++i) {
      const float v = x[i];
      y[i] = v > 0.0f ? v : slope * v;
    }
  });
}

void LeakyReLU::backward(ConstTensor, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) {
  if (din.empty()) return;
  const float a = slope_;
  elementwise_backward(out, dout, din, pool, [a](const float* y, const float* dy, std::size_t n, float* dx) {
    const float slope = a;
#pragma GCC ivdep
    for (std::size_t i = 0; i < n; ++i) {
      const float g = dy[i];
      dx[i] = y[i] > 0.0f ? g : slope * g;
    }
  });
}

void Tanh::forward(ConstTensor in, Tensor out, ThreadPool& pool) {
  elementwise(in, out, pool, [](const float* x, std::size_t n, float* y) {
    for (std::size_t i = 0; i < n; ++i) y[i] = std::tanh(x[i]);
  });
}

void Tanh::backward(ConstTensor, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) {
  if (din.empty()) return;
  elementwise_backward(out, dout, din, pool, [](const float* y, const float* dy, std::size_t n, float* dx) {
    for (std::size_t i = 0; i < n; ++i) dx[i] = dy[i] * (1.0f - y[i] * y[i]);
  });
}

void Sigmoid::forward(ConstTensor in, Tensor out, ThreadPool& pool) {
  elementwise(in, out, pool, [](const float* x, std::size_t n, float* y) {
    for (std::size_t i = 0; i < n; ++i) {
      // exp of a non-positive argument only: no overflow for any x.
      const float e = std::exp(-std::abs(x[i]));
      y[i] = x[i] >= 0.0f ? 1.0f / (1.0f + e) : e / (1.0f + e);
    }
  });
}

void Sigmoid::backward(ConstTensor, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) {
  if (din.empty()) return;
  elementwise_backward(out, dout, din, pool, [](const float* y, const float* dy, std::size_t n, float* dx) {
    for (std::size_t i = 0; i < n; ++i) dx[i] = dy[i] * y[i] * (1.0f - y[i]);
  });
}

}  // namespace gd::nn
