#include "core/nn/dropout.hpp"

#include <cstring>

#include "core/nn/check.hpp"
#include "core/nn/counter_rng.hpp"

namespace gd::nn {

Dropout::Dropout(float p, std::uint32_t stream) : p_(p), stream_(stream) {
  GD_CHECK(p >= 0.0f && p < 1.0f, "dropout p in [0, 1)");
}

Tensor Dropout::frozen_mask(Shape shape) {
  mask_view_ = mask_.tensor(shape);
  return mask_view_;
}

void Dropout::forward(ConstTensor in, Tensor out, ThreadPool& pool) {
  GD_CHECK(out.shape == in.shape, "dropout output shape");
  const DropoutMode mode = control_.mode;
  if (mode == DropoutMode::deterministic || p_ == 0.0f) {
    masked_ = false;
    if (out.data != in.data) std::memcpy(out.data, in.data, sizeof(float) * in.size());
    return;
  }
  masked_ = true;
  if (mode == DropoutMode::frozen) {
    GD_CHECK(mask_view_.shape == in.shape, "dropout frozen mask shape");
  } else {
    mask_view_ = mask_.tensor(in.shape);
  }
  const std::size_t per = in.shape.sample_size();
  const PhiloxKey key = philox_key(control_.seed);
  const float keep_scale = 1.0f / (1.0f - p_), p = p_;
  pool.parallel_for(in.shape.n, 1, [&](int begin, int end, int) {
    for (int s = begin; s < end; ++s) {
      float* m = mask_view_.sample(s);
      if (mode != DropoutMode::frozen) {
        const std::uint32_t id = control_.sample_ids ? control_.sample_ids[s] : static_cast<std::uint32_t>(s);
        for (std::size_t i = 0; i < per; i += 4) {
          const PhiloxCounter r = philox4x32_10({static_cast<std::uint32_t>(i / 4), id, control_.pass, stream_}, key);
          for (std::size_t j = 0; j < 4 && i + j < per; ++j) m[i + j] = uniform01(r[j]) >= p ? keep_scale : 0.0f;
        }
      }
      const float* x = in.sample(s);
      float* y = out.sample(s);
      for (std::size_t i = 0; i < per; ++i) y[i] = x[i] * m[i];
    }
  });
}

void Dropout::backward(ConstTensor, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) {
  if (din.empty()) return;
  GD_CHECK(dout.shape == out.shape && din.shape == out.shape, "dropout gradient shape");
  if (!masked_) {
    if (din.data != dout.data) std::memcpy(din.data, dout.data, sizeof(float) * dout.size());
    return;
  }
  GD_CHECK(mask_view_.shape == dout.shape, "dropout backward without its forward");
  const std::size_t per = dout.shape.sample_size();
  pool.parallel_for(dout.shape.n, 1, [&](int begin, int end, int) {
    const std::size_t count = per * static_cast<std::size_t>(end - begin);
    const float* m = mask_view_.sample(begin);
    const float* g = dout.sample(begin);
    float* dx = din.sample(begin);
    for (std::size_t i = 0; i < count; ++i) dx[i] = g[i] * m[i];
  });
}

}  // namespace gd::nn
