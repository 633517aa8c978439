// Plain-loop reference implementations of every layer, templated on the scalar (float to compare with
// the fast path, double for finite differences). Written for obviousness, not speed, straight from the
// definitions: kept as the algorithmic reference the tests check the fast paths against (the direct
// convolution kernels, the default, and the im2col/GEMM path; as llm.c's matmul_forward_naive). Shapes are (N,C,H,W)
// row-major; weights use torch's layouts.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace gd::nn::reference {

// y (N,Cout,OH,OW) = b[co] + sum_{ci,kh,kw} w[co][ci][kh][kw] * x[n][ci][oh*s+kh][ow*s+kw]; no padding.
// (The sum runs with the output pixel innermost, which keeps the loops plain and lets the compiler
// vectorise them; the order of the terms per output is ci, kh, kw as in the formula.)
template <class T>
void conv2d_forward(const T* x, int n, int cin, int h, int w, const T* weight, const T* bias, int cout, int k,
                    int stride, T* y) {
  const int oh = (h - k) / stride + 1, ow = (w - k) / stride + 1;
  for (int s = 0; s < n; ++s)
    for (int co = 0; co < cout; ++co) {
      T* out = y + (static_cast<std::size_t>(s) * cout + co) * oh * ow;
      std::fill(out, out + oh * ow, bias[co]);
      for (int ci = 0; ci < cin; ++ci)
        for (int a = 0; a < k; ++a)
          for (int b = 0; b < k; ++b) {
            const T wv = weight[((co * cin + ci) * k + a) * k + b];
            const T* plane = x + (static_cast<std::size_t>(s) * cin + ci) * h * w;
            for (int i = 0; i < oh; ++i)
              for (int j = 0; j < ow; ++j) out[i * ow + j] += wv * plane[(i * stride + a) * w + j * stride + b];
          }
    }
}

// dweight += dL/dweight, dbias += dL/dbias; dx = dL/dx (overwritten) unless dx is null.
template <class T>
void conv2d_backward(const T* x, int n, int cin, int h, int w, const T* weight, int cout, int k, int stride,
                     const T* dy, T* dweight, T* dbias, T* dx) {
  const int oh = (h - k) / stride + 1, ow = (w - k) / stride + 1;
  if (dx) std::fill(dx, dx + static_cast<std::size_t>(n) * cin * h * w, T(0));
  for (int s = 0; s < n; ++s)
    for (int co = 0; co < cout; ++co) {
      const T* g = dy + (static_cast<std::size_t>(s) * cout + co) * oh * ow;
      for (int p = 0; p < oh * ow; ++p) dbias[co] += g[p];
      for (int ci = 0; ci < cin; ++ci)
        for (int a = 0; a < k; ++a)
          for (int b = 0; b < k; ++b) {
            const std::size_t wi = ((co * cin + ci) * k + a) * k + b;
            const T* plane = x + (static_cast<std::size_t>(s) * cin + ci) * h * w;
            T* dplane = dx ? dx + (static_cast<std::size_t>(s) * cin + ci) * h * w : nullptr;
            T acc = 0;
            for (int i = 0; i < oh; ++i)
              for (int j = 0; j < ow; ++j) {
                const std::size_t xi = static_cast<std::size_t>(i * stride + a) * w + j * stride + b;
                acc += g[i * ow + j] * plane[xi];
                if (dplane) dplane[xi] += g[i * ow + j] * weight[wi];
              }
            dweight[wi] += acc;
          }
    }
}

// y (N,Out) = x (N,In) W^T + b, W (Out,In).
template <class T>
void dense_forward(const T* x, int n, int in, const T* weight, const T* bias, int out, T* y) {
  for (int s = 0; s < n; ++s)
    for (int o = 0; o < out; ++o) {
      T acc = bias[o];
      for (int i = 0; i < in; ++i)
        acc += weight[static_cast<std::size_t>(o) * in + i] * x[static_cast<std::size_t>(s) * in + i];
      y[static_cast<std::size_t>(s) * out + o] = acc;
    }
}

template <class T>
void dense_backward(const T* x, int n, int in, const T* weight, int out, const T* dy, T* dweight, T* dbias, T* dx) {
  if (dx) std::fill(dx, dx + static_cast<std::size_t>(n) * in, T(0));
  for (int s = 0; s < n; ++s)
    for (int o = 0; o < out; ++o) {
      const T g = dy[static_cast<std::size_t>(s) * out + o];
      dbias[o] += g;
      for (int i = 0; i < in; ++i) {
        dweight[static_cast<std::size_t>(o) * in + i] += g * x[static_cast<std::size_t>(s) * in + i];
        if (dx) dx[static_cast<std::size_t>(s) * in + i] += g * weight[static_cast<std::size_t>(o) * in + i];
      }
    }
}

template <class T>
void relu_forward(const T* x, std::size_t count, T* y) {
  for (std::size_t i = 0; i < count; ++i) y[i] = x[i] > T(0) ? x[i] : T(0);
}

// dx = dy where the input was > 0 (the kink gets 0).
template <class T>
void relu_backward(const T* x, const T* dy, std::size_t count, T* dx) {
  for (std::size_t i = 0; i < count; ++i) dx[i] = x[i] > T(0) ? dy[i] : T(0);
}

// Flatten is the identity on NCHW memory: y[n][c*H*W + h*W + w] = x[n][c][h][w].
template <class T>
void flatten_forward(const T* x, std::size_t count, T* y) {
  std::copy(x, x + count, y);
}

// y[n][c][p] = x[n][c][p] * m[n][p]: m is the binary mask (train/mc/frozen) or K (deterministic),
// one (H,W) map per sample shared by every channel.
template <class T>
void dropout_apply(const T* x, int n, int c, int hw, const T* m, T* y) {
  for (int s = 0; s < n; ++s)
    for (int ch = 0; ch < c; ++ch)
      for (int p = 0; p < hw; ++p)
        y[(static_cast<std::size_t>(s) * c + ch) * hw + p] =
            x[(static_cast<std::size_t>(s) * c + ch) * hw + p] * m[static_cast<std::size_t>(s) * hw + p];
}

// Bilinear resize with torch's align_corners=False convention (which cv::resize INTER_LINEAR follows):
// src = (dst + 0.5) * in/out - 0.5, clamped at 0; the upper neighbour is clamped to the last pixel.
template <class T>
void bilinear_resize(const T* src, int sh, int sw, int dh, int dw, T* dst) {
  auto coord = [](int d, int in, int out, int& i0, int& i1, double& f) {
    double s = (d + 0.5) * static_cast<double>(in) / out - 0.5;
    if (s < 0) s = 0;
    i0 = std::min(static_cast<int>(std::floor(s)), in - 1);
    i1 = std::min(i0 + 1, in - 1);
    f = s - i0;
  };
  for (int y = 0; y < dh; ++y) {
    int y0, y1;
    double fy;
    coord(y, sh, dh, y0, y1, fy);
    for (int x = 0; x < dw; ++x) {
      int x0, x1;
      double fx;
      coord(x, sw, dw, x0, x1, fx);
      const double top = (1 - fx) * src[y0 * sw + x0] + fx * src[y0 * sw + x1];
      const double bottom = (1 - fx) * src[y1 * sw + x0] + fx * src[y1 * sw + x1];
      dst[y * dw + x] = static_cast<T>((1 - fy) * top + fy * bottom);
    }
  }
}

// Algorithm 1, step 1: K = (1-dp) + dp * (R - min R) / (max R - min R + 1e-8), R = bilinear(G).
template <class T>
void keep_map(const T* gaze, int gh, int gw, T dp, int h, int w, T* k) {
  bilinear_resize(gaze, gh, gw, h, w, k);
  const std::size_t count = static_cast<std::size_t>(h) * w;
  const T lo = *std::min_element(k, k + count), hi = *std::max_element(k, k + count);
  for (std::size_t i = 0; i < count; ++i) k[i] = (T(1) - dp) + dp * (k[i] - lo) / (hi - lo + T(1e-8));
}

// MSE over N outputs and its gradient 2 (y - t) / N.
template <class T>
T mse_loss(const T* y, const T* target, int n, T* dy) {
  T sum = 0;
  for (int i = 0; i < n; ++i) {
    const T e = y[i] - target[i];
    sum += e * e;
    if (dy) dy[i] = T(2) * e / T(n);
  }
  return sum / T(n);
}

}  // namespace gd::nn::reference
