// Plans, packing, phase splitting and the loops around the micro-kernels of conv_direct.hpp, and the
// portable micro-kernels (plain loops over the same layouts; the build's fallback without AVX-512).
#include "core/nn/kernels/conv_direct.hpp"

#include <algorithm>
#include <cstring>

#include "core/nn/check.hpp"
#include "core/nn/kernels/conv_direct_micro.hpp"

namespace gd::nn::kernels {

namespace {

void tap_portable(int nv, int rc, const float* base, const int* src, const int* w, int taps, const float* wp,
                  const TapOut& out) {
  const int n = nv * 16;
  float acc[max_tap_rc * max_tap_nv * 16];
  std::fill(acc, acc + static_cast<long>(rc) * n, 0.0f);
  for (int t = 0; t < taps; ++t) {
    const float* s = base + src[t];
    const float* ww = wp + static_cast<long>(w[t]) * rc;
    for (int r = 0; r < rc; ++r) {
      const float b = ww[r];
      float* o = acc + static_cast<long>(r) * n;
      for (int l = 0; l < n; ++l) o[l] += b * s[l];
    }
  }
  for (int r = 0; r < out.rows; ++r) {
    const float bias = out.bias ? out.bias[r] : 0.0f;
    for (int c = 0; c < out.cols; ++c) {
      const float y = acc[r * n + c] + bias;
      out.dst[r * out.stride + c] = out.relu ? std::max(0.0f, y) : y;
    }
  }
}

void weight_grad_portable(int rcw, int kb, const WeightGradArgs& a) {
  for (int r = 0; r < a.rows; ++r)
    for (int c = 0; c < kb; ++c) {
      float acc = 0;
      for (int i = 0; i < a.count; ++i)
        for (int oy = 0; oy < a.oh; ++oy)
          for (int v = 0; v < a.nv; ++v) {
            const float* d = a.dyb + i * a.dystride + ((static_cast<long>(oy) * a.nv + v) * rcw + r) * 16;
            const float* x = a.xph + i * a.xstride + oy * a.xrow + a.xkw[c] + 16 * v;
            for (int l = 0; l < 16; ++l) acc += d[l] * x[l];
          }
      a.dw[r * a.dw_row + c] += acc;
    }
}

}  // namespace

void run_taps(Isa isa, int nv, int rc, const float* base, const int* src, const int* w, int taps, const float* wp,
              const TapOut& out) {
  TapFn f = isa == Isa::best ? avx512_tap_kernel(nv, rc) : nullptr;
  if (f)
    f(base, src, w, taps, wp, out);
  else
    tap_portable(nv, rc, base, src, w, taps, wp, out);
}

bool avx512_compiled() { return avx512_tap_kernel(1, 1) != nullptr; }

std::size_t DirectPlan::scratch_floats() const {
  const int block = std::max(rc * std::min(nv, max_tap_nv), rci * std::min(nvx, max_tap_nv)) * 16;
  return static_cast<std::size_t>(std::max(block, 2 * rci * nvx * 16));  // stride 2: both phases of a row
}

void merge_row2_portable(const float* even, const float* odd, int w, float* dst) {
  for (int j = 0; 2 * j < w; ++j) {
    dst[2 * j] = even[j];
    if (2 * j + 1 < w) dst[2 * j + 1] = odd[j];
  }
}

DirectPlan make_direct_plan(const ConvGeometry& g) {
  DirectPlan p;
  p.g = g;
  const int k = g.kernel, s = g.stride, h = g.in_h, w = g.in_w, oh = g.out_h(), ow = g.out_w();
  const int cin = g.in_channels, cout = g.out_channels;
  GD_CHECK(oh > 0 && ow > 0, "direct conv: input smaller than the kernel");
  // forward
  p.nv = ceil_div(ow, 16);
  p.pw = p.nv * 16 + (k - 1) / s;
  const int nvc = std::min(p.nv, max_tap_nv);
  p.rc = balanced(cout, std::min(max_tap_rc, (31 - nvc) / nvc));
  p.cblocks = ceil_div(cout, p.rc);
  for (int ci = 0; ci < cin; ++ci)
    for (int kh = 0; kh < k; ++kh)
      for (int kw = 0; kw < k; ++kw) {
        p.fwd_src.push_back(((ci * h + kh) * s + kw % s) * p.pw + kw / s);
        p.fwd_w.push_back((ci * k + kh) * k + kw);
      }
  // input gradient
  p.nvx = ceil_div(ceil_div(w, s), 16);
  p.dyl = (k - 1) / s;
  p.dyw = p.dyl + std::max(p.nv, p.nvx) * 16;
  const int nvxc = std::min(p.nvx, max_tap_nv);
  p.rci = balanced(cin, std::min(max_tap_rc, (31 - nvxc) / nvxc));
  p.ciblocks = ceil_div(cin, p.rci);
  for (int y = 0; y < h; ++y)
    for (int ph = 0; ph < s; ++ph) {
      p.dx_begin.push_back(static_cast<int>(p.dx_src.size()));
      for (int co = 0; co < cout; ++co)
        for (int kh = 0; kh < k; ++kh) {
          const int d = y - kh;
          if (d < 0 || d % s != 0 || d / s >= oh) continue;
          for (int kw = ph; kw < k; kw += s) {
            p.dx_src.push_back((co * oh + d / s) * p.dyw + p.dyl - kw / s);
            p.dx_w.push_back((co * k + kh) * k + kw);
          }
        }
    }
  p.dx_begin.push_back(static_cast<int>(p.dx_src.size()));
  // weight gradient
  p.kb = k <= max_w_kb ? k : ceil_div(k, ceil_div(k, max_w_kb));
  p.rcw = balanced(cout, std::min(max_w_rc, 30 / (p.kb + 1)));
  p.cpad = ceil_div(cout, p.rcw) * p.rcw;
  return p;
}

void pack_forward_weights(const DirectPlan& p, const float* w, float* wf) {
  const int taps = p.g.patch(), cout = p.g.out_channels;
  for (int cb = 0; cb < p.cblocks; ++cb)
    for (int t = 0; t < taps; ++t)
      for (int r = 0; r < p.rc; ++r) {
        const int co = cb * p.rc + r;
        wf[(static_cast<long>(cb) * taps + t) * p.rc + r] = co < cout ? w[static_cast<long>(co) * taps + t] : 0.0f;
      }
}

void pack_dx_weights(const DirectPlan& p, const float* w, float* wx) {
  const int kk = p.g.kernel * p.g.kernel, cin = p.g.in_channels, cout = p.g.out_channels;
  const int rows = cout * kk;
  for (int ib = 0; ib < p.ciblocks; ++ib)
    for (int co = 0; co < cout; ++co)
      for (int q = 0; q < kk; ++q)
        for (int r = 0; r < p.rci; ++r) {
          const int ci = ib * p.rci + r;
          wx[(static_cast<long>(ib) * rows + co * kk + q) * p.rci + r] =
              ci < cin ? w[(static_cast<long>(co) * cin + ci) * kk + q] : 0.0f;
        }
}

namespace {
// One input row src (W floats) into its s phase rows at dst (s * pw floats).
void split_row(const DirectPlan& p, SplitRow2Fn split2, const float* src, float* dst) {
  const int s = p.g.stride, w = p.g.in_w;
  if (split2) {
    split2(src, w, p.pw, dst, dst + p.pw);
    return;
  }
  for (int ph = 0; ph < s; ++ph) {
    float* row = dst + static_cast<long>(ph) * p.pw;
    int j = 0;
    if (s == 1) {
      const int n = std::min(w, p.pw);
      std::memcpy(row, src, sizeof(float) * static_cast<std::size_t>(n));
      j = n;
    } else {
      for (; j < p.pw && j * s + ph < w; ++j) row[j] = src[j * s + ph];
    }
    for (; j < p.pw; ++j) row[j] = 0.0f;
  }
}
}  // namespace

void split_phases(const DirectPlan& p, const float* x, float* xph) {
  const int s = p.g.stride, h = p.g.in_h, w = p.g.in_w;
  const SplitRow2Fn split2 = s == 2 ? avx512_split_row2() : nullptr;
  for (int ci = 0; ci < p.g.in_channels; ++ci)
    for (int y = 0; y < h; ++y) {
      const long r = static_cast<long>(ci) * h + y;
      split_row(p, split2, x + r * w, xph + r * s * p.pw);
    }
}

void split_phases_masked(const DirectPlan& p, const float* x, const float* m, float* xph, float* row) {
  const int s = p.g.stride, h = p.g.in_h, w = p.g.in_w;
  const SplitRow2Fn split2 = s == 2 ? avx512_split_row2() : nullptr;
  for (int ci = 0; ci < p.g.in_channels; ++ci)
    for (int y = 0; y < h; ++y) {
      const long r = static_cast<long>(ci) * h + y;
      const float* src = x + r * w;
      const float* my = m + static_cast<long>(y) * w;
      for (int j = 0; j < w; ++j) row[j] = src[j] * my[j];
      split_row(p, split2, row, xph + r * s * p.pw);
    }
}

int pair_width(int w, int stride) { return ceil_div(w, stride) * stride; }

void split_phases_pair(const DirectPlan& p2, int w, const float* xa, const float* ma, const float* xb, const float* mb,
                       float* xph, float* row) {
  const int s = p2.g.stride, h = p2.g.in_h, wp = pair_width(w, s);
  GD_CHECK(p2.g.in_w == 2 * wp, "pair plan width");
  const SplitRow2Fn split2 = s == 2 ? avx512_split_row2() : nullptr;
  std::fill(row, row + 2 * wp, 0.0f);  // the pads stay 0
  auto put = [w](const float* x, const float* m, float* dst) {
    if (!x) {
      std::fill(dst, dst + w, 0.0f);
    } else if (m) {
      for (int j = 0; j < w; ++j) dst[j] = x[j] * m[j];
    } else {
      std::memcpy(dst, x, sizeof(float) * static_cast<std::size_t>(w));
    }
  };
  for (int ci = 0; ci < p2.g.in_channels; ++ci)
    for (int y = 0; y < h; ++y) {
      const long r = static_cast<long>(ci) * h + y;
      put(xa ? xa + r * w : nullptr, ma ? ma + static_cast<long>(y) * w : nullptr, row);
      put(xb ? xb + r * w : nullptr, mb ? mb + static_cast<long>(y) * w : nullptr, row + wp);
      split_row(p2, split2, row, xph + r * s * p2.pw);
    }
}

void pad_output_gradient(const DirectPlan& p, const float* dy, float* dyp) {
  const int oh = p.g.out_h(), ow = p.g.out_w();
  std::memset(dyp, 0, sizeof(float) * p.dyp_floats());
  for (int co = 0; co < p.g.out_channels; ++co)
    for (int oy = 0; oy < oh; ++oy)
      std::memcpy(dyp + (static_cast<long>(co) * oh + oy) * p.dyw + p.dyl, dy + (static_cast<long>(co) * oh + oy) * ow,
                  sizeof(float) * static_cast<std::size_t>(ow));
}

void pad_output_gradient_pair(const DirectPlan& p2, int ow, const float* dya, const float* dyb, float* dyp) {
  const int s = p2.g.stride, oh = p2.g.out_h(), shift = p2.g.in_w / 2 / s;
  // b's left pad (the dyl columns before it) must fall on a's zeros, never on a's outputs.
  GD_CHECK(p2.g.in_w % (2 * s) == 0 && shift - p2.dyl >= ow && shift + ow <= p2.g.out_w(), "pair plan width");
  std::memset(dyp, 0, sizeof(float) * p2.dyp_floats());
  for (int co = 0; co < p2.g.out_channels; ++co)
    for (int oy = 0; oy < oh; ++oy) {
      float* row = dyp + (static_cast<long>(co) * oh + oy) * p2.dyw + p2.dyl;
      const long src = (static_cast<long>(co) * oh + oy) * ow;
      std::memcpy(row, dya + src, sizeof(float) * static_cast<std::size_t>(ow));
      std::memcpy(row + shift, dyb + src, sizeof(float) * static_cast<std::size_t>(ow));
    }
}

void block_output_gradient(const DirectPlan& p, const float* dy, float* dyb) {
  const int oh = p.g.out_h(), ow = p.g.out_w(), cout = p.g.out_channels;
  std::memset(dyb, 0, sizeof(float) * p.dyb_floats());
  for (int co = 0; co < cout; ++co) {
    const int cb = co / p.rcw, r = co % p.rcw;
    for (int oy = 0; oy < oh; ++oy) {
      const float* src = dy + (static_cast<long>(co) * oh + oy) * ow;
      float* dst = dyb + ((static_cast<long>(cb) * oh + oy) * p.nv * p.rcw + r) * 16;
      for (int v = 0; v < p.nv; ++v)
        std::memcpy(dst + static_cast<long>(v) * p.rcw * 16, src + 16 * v,
                    sizeof(float) * static_cast<std::size_t>(std::min(16, ow - 16 * v)));
    }
  }
}

void direct_forward(const DirectPlan& p, Isa isa, const float* xph, const float* wf, const float* b, bool relu,
                    float* y) {
  direct_forward_blocks(p, isa, xph, wf, b, relu, y, 0, p.cblocks);
}

void direct_forward_blocks(const DirectPlan& p, Isa isa, const float* xph, const float* wf, const float* b, bool relu,
                           float* y, int cb0, int cb1) {
  const int s = p.g.stride, oh = p.g.out_h(), ow = p.g.out_w(), cout = p.g.out_channels, taps = p.g.patch();
  const long row_step = static_cast<long>(s) * s * p.pw;
  for (int cb = cb0; cb < cb1; ++cb) {
    const float* wp = wf + static_cast<long>(cb) * taps * p.rc;
    const int rows = std::min(p.rc, cout - cb * p.rc);
    for (int oy = 0; oy < oh; ++oy)
      for (int v0 = 0; v0 < p.nv; v0 += max_tap_nv) {
        const int nvc = std::min(max_tap_nv, p.nv - v0), n = nvc * 16;
        const int x0 = v0 * 16;
        const TapOut o{y + (static_cast<long>(cb * p.rc) * oh + oy) * ow + x0,
                       static_cast<long>(oh) * ow,
                       b + cb * p.rc,
                       rows,
                       std::min(n, ow - x0),
                       relu};
        run_taps(isa, nvc, p.rc, xph + oy * row_step + x0, p.fwd_src.data(), p.fwd_w.data(), taps, wp, o);
      }
  }
}

namespace {

// Where the input gradient's rows go: columns [0, w) of each computed dx row to sample a, and, for
// two samples side by side (b not nullptr), columns [shift, shift + w) to sample b; a and b (Cin,H,w).
struct DxDest {
  float* a;
  float* b;
  int w, shift;
  float* row(float* x, int c, int y, int h) const { return x + (static_cast<long>(c) * h + y) * w; }
};

void backward_input(const DirectPlan& p, Isa isa, const float* dyp, const float* wx, const DxDest& d, float* scratch) {
  const int s = p.g.stride, h = p.g.in_h, cin = p.g.in_channels;
  const long wrows = static_cast<long>(p.g.out_channels) * p.g.kernel * p.g.kernel;
  for (int ib = 0; ib < p.ciblocks; ++ib) {
    const float* wp = wx + static_cast<long>(ib) * wrows * p.rci;
    const int rows = std::min(p.rci, cin - ib * p.rci);
    for (int y = 0; y < h; ++y) {
      if (s == 2) {
        // Both phases of the row into scratch (even then odd, rci rows of L each), then interleaved
        // into each sample's row.
        const int L = p.nvx * 16;
        for (int ph = 0; ph < 2; ++ph) {
          const int t0 = p.dx_begin[static_cast<std::size_t>(y * 2 + ph)];
          const int t1 = p.dx_begin[static_cast<std::size_t>(y * 2 + ph + 1)];
          float* rowbuf = scratch + static_cast<long>(ph) * p.rci * L;
          for (int v0 = 0; v0 < p.nvx; v0 += max_tap_nv) {
            const int nvc = std::min(max_tap_nv, p.nvx - v0), j0 = v0 * 16;
            if (t1 > t0)
              run_taps(isa, nvc, p.rci, dyp + j0, p.dx_src.data() + t0, p.dx_w.data() + t0, t1 - t0, wp,
                       TapOut{rowbuf + j0, L, nullptr, rows, nvc * 16, false});
            else
              for (int r = 0; r < rows; ++r) std::fill(rowbuf + r * L + j0, rowbuf + r * L + j0 + nvc * 16, 0.0f);
          }
        }
        const MergeRow2Fn merge = merge_row2_for(isa);
        for (int r = 0; r < rows; ++r) {
          const float* even = scratch + static_cast<long>(r) * L;
          const float* odd = scratch + static_cast<long>(p.rci + r) * L;
          const int c = ib * p.rci + r;
          merge(even, odd, d.w, d.row(d.a, c, y, h));
          if (d.b) merge(even + d.shift / 2, odd + d.shift / 2, d.w, d.row(d.b, c, y, h));
        }
        continue;
      }
      for (int ph = 0; ph < s; ++ph) {
        const int t0 = p.dx_begin[static_cast<std::size_t>(y * s + ph)];
        const int t1 = p.dx_begin[static_cast<std::size_t>(y * s + ph + 1)];
        for (int v0 = 0; v0 < p.nvx; v0 += max_tap_nv) {
          const int nvc = std::min(max_tap_nv, p.nvx - v0), n = nvc * 16, j0 = v0 * 16;
          if (s == 1 && t1 > t0 && !d.b) {  // unit stride, one sample: the block's sums are dx itself
            run_taps(isa, nvc, p.rci, dyp + j0, p.dx_src.data() + t0, p.dx_w.data() + t0, t1 - t0, wp,
                     TapOut{d.row(d.a, ib * p.rci, y, h) + j0, static_cast<long>(h) * d.w, nullptr, rows,
                            std::min(n, d.w - j0), false});
            continue;
          }
          if (t1 > t0)
            run_taps(isa, nvc, p.rci, dyp + j0, p.dx_src.data() + t0, p.dx_w.data() + t0, t1 - t0, wp,
                     TapOut{scratch, n, nullptr, p.rci, n, false});
          else
            std::fill(scratch, scratch + static_cast<long>(p.rci) * n, 0.0f);
          for (int r = 0; r < rows; ++r) {
            const float* src = scratch + static_cast<long>(r) * n;
            float* da = d.row(d.a, ib * p.rci + r, y, h);
            float* db = d.b ? d.row(d.b, ib * p.rci + r, y, h) : nullptr;
            if (s == 1) {  // two samples: the columns of each, in one piece
              auto put = [&](float* dst, int first) {
                const int c0 = std::max(j0, first), c1 = std::min(j0 + n, first + d.w);
                if (c1 > c0)
                  std::memcpy(dst + c0 - first, src + c0 - j0, sizeof(float) * static_cast<std::size_t>(c1 - c0));
              };
              put(da, 0);
              put(db, d.shift);
              continue;
            }
            for (int l = 0; l < n; ++l) {
              const int col = (j0 + l) * s + ph;
              if (col < d.w)
                da[col] = src[l];
              else if (db && col >= d.shift && col < d.shift + d.w)
                db[col - d.shift] = src[l];
            }
          }
        }
      }
    }
  }
}

}  // namespace

void direct_backward_input(const DirectPlan& p, Isa isa, const float* dyp, const float* wx, float* dx, float* scratch) {
  backward_input(p, isa, dyp, wx, DxDest{dx, nullptr, p.g.in_w, 0}, scratch);
}

void direct_backward_input_pair(const DirectPlan& p2, Isa isa, const float* dyp, const float* wx, int w, float* dxa,
                                float* dxb, float* scratch) {
  const int wp = p2.g.in_w / 2;
  GD_CHECK(wp == pair_width(w, p2.g.stride), "pair plan width");
  backward_input(p2, isa, dyp, wx, DxDest{dxa, dxb, w, wp}, scratch);
}

void direct_backward_weights(const DirectPlan& p, Isa isa, const float* xph, const float* dyb, int count, float* dw) {
  const int s = p.g.stride, k = p.g.kernel, h = p.g.in_h, cin = p.g.in_channels, cout = p.g.out_channels;
  const int oh = p.g.out_h();
  WeightGradArgs a{};
  a.xstride = static_cast<long>(p.xph_floats());
  a.dystride = static_cast<long>(p.dyb_floats());
  a.xrow = static_cast<long>(s) * s * p.pw;
  a.count = count;
  a.oh = oh;
  a.nv = p.nv;
  const long block = static_cast<long>(oh) * p.nv * p.rcw * 16;
  a.dw_row = static_cast<long>(cin) * k * k;
  for (int cb = 0; cb < p.cpad / p.rcw; ++cb) {
    const int rows = std::min(p.rcw, cout - cb * p.rcw);
    a.dyb = dyb + cb * block;
    a.rows = rows;
    for (int ci = 0; ci < cin; ++ci)
      for (int kh = 0; kh < k; ++kh) {
        a.xph = xph + (static_cast<long>(ci) * h + kh) * s * p.pw;
        for (int kw0 = 0; kw0 < k; kw0 += p.kb) {
          const int kbc = std::min(p.kb, k - kw0);
          for (int c = 0; c < kbc; ++c) a.xkw[c] = ((kw0 + c) % s) * p.pw + (kw0 + c) / s;
          a.dw = dw + ((static_cast<long>(cb * p.rcw) * cin + ci) * k + kh) * k + kw0;
          WeightGradFn f = isa == Isa::best ? avx512_weight_grad_kernel(p.rcw, kbc) : nullptr;
          if (f)
            f(a);
          else
            weight_grad_portable(p.rcw, kbc, a);
        }
      }
  }
}

}  // namespace gd::nn::kernels
