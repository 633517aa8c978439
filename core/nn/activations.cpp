#include "core/nn/activations.hpp"

#include <algorithm>
#include <cstring>

#include "core/nn/check.hpp"

namespace gd::nn {

void ReLU::forward(ConstTensor in, Tensor out, ThreadPool& pool) {
  GD_CHECK(out.shape == in.shape, "relu output shape");
  const std::size_t per = in.shape.sample_size();
  pool.parallel_for(in.shape.n, rows_grain(per), [&](int begin, int end, int) {
    const float* x = in.sample(begin);
    float* y = out.sample(begin);
    const std::size_t count = per * static_cast<std::size_t>(end - begin);
    for (std::size_t i = 0; i < count; ++i) y[i] = x[i] > 0.0f ? x[i] : 0.0f;
  });
}

void ReLU::backward(ConstTensor, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) {
  if (din.empty()) return;
  GD_CHECK(dout.shape == out.shape && din.shape == out.shape, "relu gradient shape");
  const std::size_t per = out.shape.sample_size();
  pool.parallel_for(out.shape.n, rows_grain(per), [&](int begin, int end, int) {
    const float* y = out.sample(begin);
    const float* dy = dout.sample(begin);
    float* dx = din.sample(begin);
    const std::size_t count = per * static_cast<std::size_t>(end - begin);
    for (std::size_t i = 0; i < count; ++i) dx[i] = y[i] > 0.0f ? dy[i] : 0.0f;
  });
}

void Flatten::forward(ConstTensor in, Tensor out, ThreadPool&) {
  GD_CHECK(out.shape == output_shape(in.shape), "flatten output shape");
  if (out.data != in.data) std::memcpy(out.data, in.data, sizeof(float) * in.size());
}

void Flatten::backward(ConstTensor in, ConstTensor, ConstTensor dout, Tensor din, ThreadPool&) {
  if (din.empty()) return;
  GD_CHECK(din.size() == in.size() && dout.size() == in.size(), "flatten gradient shape");
  if (din.data != dout.data) std::memcpy(din.data, dout.data, sizeof(float) * in.size());
}

}  // namespace gd::nn
