#include "core/nn/kernels/conv2d_gemm.hpp"

#include <cstring>

#include "core/nn/kernels/gemm.hpp"

namespace gd::nn::kernels {

void im2col(const ConvGeometry& g, const float* x, float* col, int ld, int col0) {
  const int oh = g.out_h(), ow = g.out_w(), k = g.kernel, s = g.stride;
  for (int ci = 0; ci < g.in_channels; ++ci) {
    const float* plane = x + static_cast<long>(ci) * g.in_h * g.in_w;
    for (int kh = 0; kh < k; ++kh) {
      for (int kw = 0; kw < k; ++kw) {
        float* dst = col + static_cast<long>((ci * k + kh) * k + kw) * ld + col0;
        for (int y = 0; y < oh; ++y) {
          const float* src = plane + static_cast<long>(y * s + kh) * g.in_w + kw;
          float* d = dst + y * ow;
          if (s == 1) {
            std::memcpy(d, src, sizeof(float) * static_cast<std::size_t>(ow));
          } else {
            for (int xo = 0; xo < ow; ++xo) d[xo] = src[xo * s];
          }
        }
      }
    }
  }
}

void col2im_add(const ConvGeometry& g, const float* col, int ld, int col0, float* dx) {
  const int oh = g.out_h(), ow = g.out_w(), k = g.kernel, s = g.stride;
  for (int ci = 0; ci < g.in_channels; ++ci) {
    float* plane = dx + static_cast<long>(ci) * g.in_h * g.in_w;
    for (int kh = 0; kh < k; ++kh) {
      for (int kw = 0; kw < k; ++kw) {
        const float* src = col + static_cast<long>((ci * k + kh) * k + kw) * ld + col0;
        for (int y = 0; y < oh; ++y) {
          float* d = plane + static_cast<long>(y * s + kh) * g.in_w + kw;
          const float* c = src + y * ow;
          for (int xo = 0; xo < ow; ++xo) d[xo * s] += c[xo];
        }
      }
    }
  }
}

void conv2d_forward_group(const ConvGeometry& g, const float* x, int count, const float* w, const float* b, float* y,
                          float* col, float* tmp) {
  const int P = g.pixels(), K = g.patch(), C = g.out_channels, ld = P * count;
  for (int s = 0; s < count; ++s) im2col(g, x + static_cast<long>(s) * g.in_size(), col, ld, s * P);
  // One sample writes straight into its (Cout x P) output; a group goes through tmp (Cout x count*P).
  float* out = count == 1 ? y : tmp;
  sgemm(false, false, C, ld, K, w, K, col, ld, 0.0f, out, ld);
  for (int s = 0; s < count; ++s) {
    float* ys = y + static_cast<long>(s) * g.out_size();
    for (int c = 0; c < C; ++c) {
      const float* src = out + static_cast<long>(c) * ld + s * P;
      float* dst = ys + static_cast<long>(c) * P;
      const float bias = b[c];
      for (int p = 0; p < P; ++p) dst[p] = src[p] + bias;
    }
  }
}

void conv2d_backward_group(const ConvGeometry& g, const float* x, const float* dy, int count, const float* w, float* dw,
                           float* db, float* dx, float* col, float* tmp, float* dcol) {
  const int P = g.pixels(), K = g.patch(), C = g.out_channels, ld = P * count;
  for (int s = 0; s < count; ++s) im2col(g, x + static_cast<long>(s) * g.in_size(), col, ld, s * P);
  const float* dyg = dy;
  if (count > 1) {
    for (int s = 0; s < count; ++s)
      for (int c = 0; c < C; ++c)
        std::memcpy(tmp + static_cast<long>(c) * ld + s * P, dy + static_cast<long>(s) * g.out_size() + c * P,
                    sizeof(float) * static_cast<std::size_t>(P));
    dyg = tmp;
  }
  for (int c = 0; c < C; ++c) {
    const float* row = dyg + static_cast<long>(c) * ld;
    float sum = 0;
    for (int p = 0; p < ld; ++p) sum += row[p];
    db[c] += sum;
  }
  // dW (Cout x K) += dY (Cout x ld) col^T (ld x K)
  sgemm(false, true, C, K, ld, dyg, ld, col, ld, 1.0f, dw, K);
  if (dx) {
    // dcol (K x ld) = W^T (K x Cout) dY (Cout x ld)
    sgemm(true, false, K, ld, C, w, K, dyg, ld, 0.0f, dcol, ld);
    for (int s = 0; s < count; ++s) {
      float* dxs = dx + static_cast<long>(s) * g.in_size();
      std::memset(dxs, 0, sizeof(float) * static_cast<std::size_t>(g.in_size()));
      col2im_add(g, dcol, ld, s * P, dxs);
    }
  }
}

}  // namespace gd::nn::kernels
