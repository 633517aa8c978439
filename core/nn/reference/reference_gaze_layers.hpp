// Plain-loop references of the gaze network's layers (the Pix2Pix U-Net and PatchGAN, docs/gaze-network.md),
// templated on the scalar (float to compare with the fast path, double for finite differences), written
// straight from the definitions as torch states them. Shapes are (N,C,H,W) row-major; weights use torch's
// layouts (ConvTranspose2d: (Cin,Cout,K,K)). The tests check the fast layers against these.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>

namespace gd::nn::reference {

// Zero padding of p pixels on each side: y (N,C,H+2p,W+2p), y[n][c][i+p][j+p] = x[n][c][i][j], 0 elsewhere.
template <class T>
void pad2d_forward(const T* x, int n, int c, int h, int w, int p, T* y) {
  const int ph = h + 2 * p, pw = w + 2 * p;
  std::fill(y, y + static_cast<std::size_t>(n) * c * ph * pw, T(0));
  for (int s = 0; s < n * c; ++s)
    for (int i = 0; i < h; ++i)
      for (int j = 0; j < w; ++j)
        y[(static_cast<std::size_t>(s) * ph + i + p) * pw + j + p] = x[(static_cast<std::size_t>(s) * h + i) * w + j];
}

// dx = the centre of dy.
template <class T>
void pad2d_backward(const T* dy, int n, int c, int h, int w, int p, T* dx) {
  const int ph = h + 2 * p, pw = w + 2 * p;
  for (int s = 0; s < n * c; ++s)
    for (int i = 0; i < h; ++i)
      for (int j = 0; j < w; ++j)
        dx[(static_cast<std::size_t>(s) * h + i) * w + j] = dy[(static_cast<std::size_t>(s) * ph + i + p) * pw + j + p];
}

// Transposed convolution (torch.nn.ConvTranspose2d, no output padding, dilation 1):
//   OH = (H-1)*s - 2p + K, OW = (W-1)*s - 2p + K,
//   y[n][co][oy][ox] = b[co] + sum over ci, ih, iw, kh, kw with ih*s - p + kh = oy and iw*s - p + kw = ox
//                      of x[n][ci][ih][iw] * w[ci][co][kh][kw].
// Each input pixel scatters its K x K stamp, weighted by w, into the output.
template <class T>
void conv_transpose2d_forward(const T* x, int n, int cin, int h, int w, const T* weight, const T* bias, int cout, int k,
                              int stride, int pad, T* y) {
  const int oh = (h - 1) * stride - 2 * pad + k, ow = (w - 1) * stride - 2 * pad + k;
  for (int s = 0; s < n; ++s) {
    for (int co = 0; co < cout; ++co) {
      T* out = y + (static_cast<std::size_t>(s) * cout + co) * oh * ow;
      std::fill(out, out + oh * ow, bias[co]);
    }
    for (int ci = 0; ci < cin; ++ci)
      for (int i = 0; i < h; ++i)
        for (int j = 0; j < w; ++j) {
          const T v = x[((static_cast<std::size_t>(s) * cin + ci) * h + i) * w + j];
          for (int co = 0; co < cout; ++co)
            for (int a = 0; a < k; ++a)
              for (int b = 0; b < k; ++b) {
                const int oy = i * stride - pad + a, ox = j * stride - pad + b;
                if (oy < 0 || oy >= oh || ox < 0 || ox >= ow) continue;
                y[((static_cast<std::size_t>(s) * cout + co) * oh + oy) * ow + ox] +=
                    v * weight[((static_cast<std::size_t>(ci) * cout + co) * k + a) * k + b];
              }
        }
  }
}

// dweight += dL/dweight, dbias += dL/dbias; dx = dL/dx (overwritten) unless dx is null.
template <class T>
void conv_transpose2d_backward(const T* x, int n, int cin, int h, int w, const T* weight, int cout, int k, int stride,
                               int pad, const T* dy, T* dweight, T* dbias, T* dx) {
  const int oh = (h - 1) * stride - 2 * pad + k, ow = (w - 1) * stride - 2 * pad + k;
  for (int s = 0; s < n; ++s) {
    for (int co = 0; co < cout; ++co)
      for (int p = 0; p < oh * ow; ++p) dbias[co] += dy[(static_cast<std::size_t>(s) * cout + co) * oh * ow + p];
    for (int ci = 0; ci < cin; ++ci)
      for (int i = 0; i < h; ++i)
        for (int j = 0; j < w; ++j) {
          const std::size_t xi = ((static_cast<std::size_t>(s) * cin + ci) * h + i) * w + j;
          T acc = 0;
          for (int co = 0; co < cout; ++co)
            for (int a = 0; a < k; ++a)
              for (int b = 0; b < k; ++b) {
                const int oy = i * stride - pad + a, ox = j * stride - pad + b;
                if (oy < 0 || oy >= oh || ox < 0 || ox >= ow) continue;
                const T g = dy[((static_cast<std::size_t>(s) * cout + co) * oh + oy) * ow + ox];
                const std::size_t wi = ((static_cast<std::size_t>(ci) * cout + co) * k + a) * k + b;
                dweight[wi] += g * x[xi];
                acc += g * weight[wi];
              }
          if (dx) dx[xi] = acc;
        }
  }
}

// Instance normalisation with affine parameters (torch.nn.InstanceNorm2d(affine=True)): per sample and
// channel, mean and biased variance over the H*W pixels, y = gamma[c] (x - mean) / sqrt(var + eps) + beta[c].
template <class T>
void instance_norm_forward(const T* x, int n, int c, int hw, const T* gamma, const T* beta, T eps, T* y) {
  for (int s = 0; s < n; ++s)
    for (int ch = 0; ch < c; ++ch) {
      const T* p = x + (static_cast<std::size_t>(s) * c + ch) * hw;
      T* q = y + (static_cast<std::size_t>(s) * c + ch) * hw;
      T mean = 0, var = 0;
      for (int i = 0; i < hw; ++i) mean += p[i];
      mean /= T(hw);
      for (int i = 0; i < hw; ++i) var += (p[i] - mean) * (p[i] - mean);
      var /= T(hw);
      const T rstd = T(1) / std::sqrt(var + eps);
      for (int i = 0; i < hw; ++i) q[i] = gamma[ch] * (p[i] - mean) * rstd + beta[ch];
    }
}

// dgamma, dbeta accumulate; dx = rstd * (g - mean(g) - xhat * mean(g * xhat)) with g = dy * gamma.
template <class T>
void instance_norm_backward(const T* x, int n, int c, int hw, const T* gamma, T eps, const T* dy, T* dgamma, T* dbeta,
                            T* dx) {
  for (int s = 0; s < n; ++s)
    for (int ch = 0; ch < c; ++ch) {
      const std::size_t at = (static_cast<std::size_t>(s) * c + ch) * hw;
      const T* p = x + at;
      const T* g = dy + at;
      T mean = 0, var = 0;
      for (int i = 0; i < hw; ++i) mean += p[i];
      mean /= T(hw);
      for (int i = 0; i < hw; ++i) var += (p[i] - mean) * (p[i] - mean);
      var /= T(hw);
      const T rstd = T(1) / std::sqrt(var + eps);
      T sum_g = 0, sum_gx = 0;
      for (int i = 0; i < hw; ++i) {
        const T xhat = (p[i] - mean) * rstd;
        dgamma[ch] += g[i] * xhat;
        dbeta[ch] += g[i];
        sum_g += g[i] * gamma[ch];
        sum_gx += g[i] * gamma[ch] * xhat;
      }
      if (!dx) continue;
      for (int i = 0; i < hw; ++i) {
        const T xhat = (p[i] - mean) * rstd;
        dx[at + i] = rstd * (g[i] * gamma[ch] - sum_g / T(hw) - xhat * sum_gx / T(hw));
      }
    }
}

// Leaky ReLU: y = x for x > 0, slope * x otherwise; dx = dy * (x > 0 ? 1 : slope).
template <class T>
void leaky_relu_forward(const T* x, std::size_t count, T slope, T* y) {
  for (std::size_t i = 0; i < count; ++i) y[i] = x[i] > T(0) ? x[i] : slope * x[i];
}
template <class T>
void leaky_relu_backward(const T* x, const T* dy, std::size_t count, T slope, T* dx) {
  for (std::size_t i = 0; i < count; ++i) dx[i] = x[i] > T(0) ? dy[i] : slope * dy[i];
}

// tanh and the logistic sigmoid 1 / (1 + exp(-x)), with their derivatives 1 - tanh^2 and s (1 - s).
template <class T>
void tanh_forward(const T* x, std::size_t count, T* y) {
  for (std::size_t i = 0; i < count; ++i) y[i] = std::tanh(x[i]);
}
template <class T>
void tanh_backward(const T* x, const T* dy, std::size_t count, T* dx) {
  for (std::size_t i = 0; i < count; ++i) dx[i] = dy[i] * (T(1) - std::tanh(x[i]) * std::tanh(x[i]));
}
template <class T>
void sigmoid_forward(const T* x, std::size_t count, T* y) {
  for (std::size_t i = 0; i < count; ++i) y[i] = T(1) / (T(1) + std::exp(-x[i]));
}
template <class T>
void sigmoid_backward(const T* x, const T* dy, std::size_t count, T* dx) {
  for (std::size_t i = 0; i < count; ++i) {
    const T s = T(1) / (T(1) + std::exp(-x[i]));
    dx[i] = dy[i] * s * (T(1) - s);
  }
}

// Channel concatenation (torch.cat([a, b], 1)): y (N,Ca+Cb,H,W), y[n][c] = a[n][c] for c < Ca, b[n][c-Ca] else.
template <class T>
void concat_forward(const T* a, const T* b, int n, int ca, int cb, int hw, T* y) {
  for (int s = 0; s < n; ++s)
    for (int c = 0; c < ca + cb; ++c)
      for (int i = 0; i < hw; ++i)
        y[(static_cast<std::size_t>(s) * (ca + cb) + c) * hw + i] =
            c < ca ? a[(static_cast<std::size_t>(s) * ca + c) * hw + i]
                   : b[(static_cast<std::size_t>(s) * cb + c - ca) * hw + i];
}
template <class T>
void concat_backward(const T* dy, int n, int ca, int cb, int hw, T* da, T* db) {
  for (int s = 0; s < n; ++s)
    for (int c = 0; c < ca + cb; ++c)
      for (int i = 0; i < hw; ++i) {
        const T g = dy[(static_cast<std::size_t>(s) * (ca + cb) + c) * hw + i];
        if (c < ca)
          da[(static_cast<std::size_t>(s) * ca + c) * hw + i] = g;
        else
          db[(static_cast<std::size_t>(s) * cb + c - ca) * hw + i] = g;
      }
}

// Inverted dropout with a given mask m (0 or 1/(1-p) per element): y = x * m, dx = dy * m.
template <class T>
void dropout_forward(const T* x, const T* m, std::size_t count, T* y) {
  for (std::size_t i = 0; i < count; ++i) y[i] = x[i] * m[i];
}

// Mean absolute error over `count` values and its gradient sign(y - t) / count (0 where y == t).
template <class T>
T l1_loss(const T* y, const T* target, std::size_t count, T* dy) {
  T sum = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const T e = y[i] - target[i];
    sum += std::abs(e);
    if (dy) dy[i] = (e > T(0) ? T(1) : e < T(0) ? T(-1) : T(0)) / T(count);
  }
  return sum / T(count);
}

// Binary cross-entropy of logits z against a constant label t in {0, 1}, mean over `count` values:
// mean(-t log s(z) - (1-t) log(1 - s(z))) computed as max(z,0) - z t + log(1 + exp(-|z|)); dz = (s(z) - t) / count.
template <class T>
T bce_with_logits(const T* z, T target, std::size_t count, T* dz) {
  T sum = 0;
  for (std::size_t i = 0; i < count; ++i) {
    sum += std::max(z[i], T(0)) - z[i] * target + std::log1p(std::exp(-std::abs(z[i])));
    if (dz) dz[i] = (T(1) / (T(1) + std::exp(-z[i])) - target) / T(count);
  }
  return sum / T(count);
}

}  // namespace gd::nn::reference
