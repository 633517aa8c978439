#include "core/nn/gaze_activations.hpp"

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>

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

// y[0..16) = sigmoid(x[0..16)) within 4 ulp (a test checks every exponent), in GCC's vector types (16 lanes whatever
// the ISA: one AVX-512 register, or two or four narrower ones); std::exp is a scalar call per element. The sigmoid
// takes exp of -|x| only (no overflow): Cephes' expf, z = n ln2 + r with |r| <= ln2/2 (ln2 in two
// parts so that n ln2 is exact), a degree-7 polynomial for e^r, and 2^n put into the exponent bits;
// exp(z) is 0 below -87.3 (where it would be subnormal) and NaN stays NaN. Pointers, not vector
// arguments, so that no function's ABI depends on the ISA.
void sigmoid16(const float* x, float* y) {
  using f16 = float __attribute__((vector_size(64)));
  using i16 = std::int32_t __attribute__((vector_size(64)));
  f16 v;
  std::memcpy(&v, x, sizeof v);
  const f16 z = std::bit_cast<f16>(std::bit_cast<i16>(v) | INT32_MIN);  // -|v|
  const f16 zc = z > -88.0f ? z : -88.0f;
  const i16 k = __builtin_convertvector(zc * 1.44269504088896341f - 0.5f, i16);  // round(), as zc <= 0
  const f16 n = __builtin_convertvector(k, f16);
  const f16 r = (zc - n * 0.693359375f) + n * 2.12194440e-4f;
  f16 p = r * 1.9875691500e-4f + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const f16 e0 = (p * r * r + r + 1.0f) * std::bit_cast<f16>((k + 127) << 23);
  const f16 e1 = z < -87.3f ? 0.0f : e0;
  const f16 e = z == z ? e1 : z;
  const f16 out = (v >= 0.0f ? 1.0f : e) / (1.0f + e);
  std::memcpy(y, &out, sizeof out);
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
    std::size_t i = 0;
    for (; i + 16 <= n; i += 16) sigmoid16(x + i, y + i);
    if (i < n) {  // the tail through a zero-padded block, with the same arithmetic
      float in[16] = {}, out[16];
      std::memcpy(in, x + i, sizeof(float) * (n - i));
      sigmoid16(in, out);
      std::memcpy(y + i, out, sizeof(float) * (n - i));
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
