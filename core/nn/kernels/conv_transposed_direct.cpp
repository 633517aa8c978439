// The stride-2 transposed convolution on the tap micro-kernel (conv_transposed_direct.hpp).
#include "core/nn/kernels/conv_transposed_direct.hpp"

#include <algorithm>
#include <cstring>

#include "core/nn/check.hpp"
#include "core/nn/kernels/conv_direct_micro.hpp"

namespace gd::nn::kernels {

TransposedPlan make_transposed_plan(int in_channels, int in_h, int in_w, int out_channels, int kernel, int padding) {
  TransposedPlan p;
  const int k = kernel;
  p.in_channels = in_channels;
  p.in_h = in_h;
  p.in_w = in_w;
  p.out_channels = out_channels;
  p.kernel = k;
  p.padding = padding;
  p.out_h = 2 * (in_h - 1) - 2 * padding + k;
  p.out_w = 2 * (in_w - 1) - 2 * padding + k;
  GD_CHECK(in_channels > 0 && out_channels > 0 && in_h > 0 && in_w > 0 && padding >= 0 && padding < k && p.out_h > 0 &&
               p.out_w > 0,
           "transposed conv plan sizes");
  p.nv = ceil_div(ceil_div(p.out_w, 2), 16);
  // dj = (b + p - kw) / 2 over the phases b and columns kw of matching parity.
  int lo = 0, hi = 0;
  for (int b = 0; b < 2; ++b)
    for (int kw = 0; kw < k; ++kw)
      if ((b + padding - kw) % 2 == 0) {
        lo = std::min(lo, (b + padding - kw) / 2);
        hi = std::max(hi, (b + padding - kw) / 2);
      }
  p.xl = -lo;
  p.xw = p.xl + std::max(in_w, p.nv * 16 + hi);
  const int nvc = std::min(p.nv, max_tap_nv);
  p.rc = balanced(out_channels, std::min(max_tap_rc, (31 - nvc) / nvc));
  p.cblocks = ceil_div(out_channels, p.rc);
  for (int oy = 0; oy < p.out_h; ++oy)
    for (int b = 0; b < 2; ++b) {
      p.begin.push_back(static_cast<int>(p.src.size()));
      for (int ci = 0; ci < in_channels; ++ci)
        for (int kh = 0; kh < k; ++kh) {
          const int d = oy + padding - kh;
          if (d < 0 || d % 2 != 0 || d / 2 >= in_h) continue;
          for (int kw = 0; kw < k; ++kw) {
            if ((b + padding - kw) % 2 != 0) continue;
            p.src.push_back((ci * in_h + d / 2) * p.xw + p.xl + (b + padding - kw) / 2);
            p.w.push_back((ci * k + kh) * k + kw);
          }
        }
    }
  p.begin.push_back(static_cast<int>(p.src.size()));
  return p;
}

void pack_transposed_weights(const TransposedPlan& p, const float* w, float* wp) {
  const int kk = p.kernel * p.kernel, rows = p.in_channels * kk;
  for (int cb = 0; cb < p.cblocks; ++cb)
    for (int ci = 0; ci < p.in_channels; ++ci)
      for (int q = 0; q < kk; ++q)
        for (int r = 0; r < p.rc; ++r) {
          const int co = cb * p.rc + r;
          wp[(static_cast<long>(cb) * rows + ci * kk + q) * p.rc + r] =
              co < p.out_channels ? w[(static_cast<long>(ci) * p.out_channels + co) * kk + q] : 0.0f;
        }
}

void pad_transposed_input(const TransposedPlan& p, const float* x, float* xp) {
  for (int row = 0; row < p.in_channels * p.in_h; ++row) {
    float* dst = xp + static_cast<long>(row) * p.xw;
    std::fill(dst, dst + p.xl, 0.0f);
    std::memcpy(dst + p.xl, x + static_cast<long>(row) * p.in_w, sizeof(float) * static_cast<std::size_t>(p.in_w));
    std::fill(dst + p.xl + p.in_w, dst + p.xw, 0.0f);
  }
}

void transposed_forward(const TransposedPlan& p, Isa isa, const float* xp, const float* wp, const float* bias, float* y,
                        float* scratch) {
  const long wrows = static_cast<long>(p.in_channels) * p.kernel * p.kernel;
  const int L = p.nv * 16;
  const MergeRow2Fn merge = merge_row2_for(isa);
  for (int cb = 0; cb < p.cblocks; ++cb) {
    const float* wc = wp + static_cast<long>(cb) * wrows * p.rc;
    const float* bc = bias ? bias + cb * p.rc : nullptr;
    const int rows = std::min(p.rc, p.out_channels - cb * p.rc);
    for (int oy = 0; oy < p.out_h; ++oy) {
      // Both phases of the row into scratch (even then odd, rc rows of L each), then interleaved.
      for (int b = 0; b < 2; ++b) {
        const int t0 = p.begin[static_cast<std::size_t>(2 * oy + b)];
        const int t1 = p.begin[static_cast<std::size_t>(2 * oy + b + 1)];
        float* rowbuf = scratch + static_cast<long>(b) * p.rc * L;
        for (int v0 = 0; v0 < p.nv; v0 += max_tap_nv) {
          const int nvc = std::min(max_tap_nv, p.nv - v0), j0 = v0 * 16;
          if (t1 > t0) {
            run_taps(isa, nvc, p.rc, xp + j0, p.src.data() + t0, p.w.data() + t0, t1 - t0, wc,
                     TapOut{rowbuf + j0, L, bc, rows, nvc * 16, false});
          } else {
            for (int r = 0; r < rows; ++r)
              std::fill(rowbuf + r * L + j0, rowbuf + r * L + j0 + nvc * 16, bc ? bc[r] : 0.0f);
          }
        }
      }
      for (int r = 0; r < rows; ++r)
        merge(scratch + static_cast<long>(r) * L, scratch + static_cast<long>(p.rc + r) * L, p.out_w,
              y + (static_cast<long>(cb * p.rc + r) * p.out_h + oy) * p.out_w);
    }
  }
}

}  // namespace gd::nn::kernels
