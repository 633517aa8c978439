#include "core/nn/conv_transpose2d.hpp"

#include <algorithm>
#include <cstring>

#include "core/nn/check.hpp"
#include "core/nn/kernels/gemm.hpp"

namespace gd::nn {

namespace {

// The input columns [lo, hi] whose stamp column kw lands inside the output: 0 <= iw*s - p + kw < OW.
void valid_range(int kw, int in, int out, int s, int p, int& lo, int& hi) {
  const int a = p - kw;  // iw*s >= a
  lo = a <= 0 ? 0 : (a + s - 1) / s;
  const int b = out - 1 + p - kw;  // iw*s <= b
  hi = b < 0 ? -1 : std::min(in - 1, b / s);
}

// y (Cout,OH,OW) += col2im(col), columns [c0, c0 + H*W) of col (rows x ld).
void scatter(const ConvTransposeGeometry& g, const float* col, int ld, int c0, float* y) {
  const int k = g.kernel, s = g.stride, p = g.padding, oh = g.out_h(), ow = g.out_w();
  for (int co = 0; co < g.out_channels; ++co) {
    float* plane = y + static_cast<std::size_t>(co) * oh * ow;
    for (int kh = 0; kh < k; ++kh)
      for (int kw = 0; kw < k; ++kw) {
        const float* src = col + static_cast<std::size_t>((co * k + kh) * k + kw) * ld + c0;
        int lo, hi;
        valid_range(kw, g.in_w, ow, s, p, lo, hi);
        for (int ih = 0; ih < g.in_h; ++ih) {
          const int oy = ih * s - p + kh;
          if (oy < 0 || oy >= oh) continue;
          const long base = static_cast<long>(oy) * ow - p + kw;  // output index of iw = 0
          const float* c = src + static_cast<std::size_t>(ih) * g.in_w;
          for (int iw = lo; iw <= hi; ++iw) plane[base + static_cast<long>(iw) * s] += c[iw];
        }
      }
  }
}

// col (rows x ld), columns [c0, c0 + H*W) <- the stamps of dy (Cout,OH,OW) (0 outside the output).
void gather(const ConvTransposeGeometry& g, const float* dy, float* col, int ld, int c0) {
  const int k = g.kernel, s = g.stride, p = g.padding, oh = g.out_h(), ow = g.out_w();
  for (int co = 0; co < g.out_channels; ++co) {
    const float* plane = dy + static_cast<std::size_t>(co) * oh * ow;
    for (int kh = 0; kh < k; ++kh)
      for (int kw = 0; kw < k; ++kw) {
        float* dst = col + static_cast<std::size_t>((co * k + kh) * k + kw) * ld + c0;
        int lo, hi;
        valid_range(kw, g.in_w, ow, s, p, lo, hi);
        for (int ih = 0; ih < g.in_h; ++ih) {
          float* d = dst + static_cast<std::size_t>(ih) * g.in_w;
          const int oy = ih * s - p + kh;
          if (oy < 0 || oy >= oh) {
            std::fill(d, d + g.in_w, 0.0f);
            continue;
          }
          const long base = static_cast<long>(oy) * ow - p + kw;
          for (int iw = 0; iw < lo; ++iw) d[iw] = 0.0f;
          for (int iw = lo; iw <= hi; ++iw) d[iw] = plane[base + static_cast<long>(iw) * s];
          for (int iw = std::max(lo, hi + 1); iw < g.in_w; ++iw) d[iw] = 0.0f;
        }
      }
  }
}

int group_size(const ConvTransposeGeometry& g, int batch) { return kernels::gemm_group_size(g.pixels(), batch); }

// The group's inputs side by side: xg (Cin x count*P); one sample is used in place.
const float* group_input(const ConvTransposeGeometry& g, const float* x, int count, float* xg) {
  if (count == 1) return x;
  const int P = g.pixels(), ld = P * count;
  for (int s = 0; s < count; ++s)
    for (int ci = 0; ci < g.in_channels; ++ci)
      std::memcpy(xg + static_cast<std::size_t>(ci) * ld + static_cast<std::size_t>(s) * P,
                  x + static_cast<std::size_t>(s) * g.in_size() + static_cast<std::size_t>(ci) * P,
                  sizeof(float) * static_cast<std::size_t>(P));
  return xg;
}

}  // namespace

ConvTranspose2D::ConvTranspose2D(ParameterArena& arena, const std::string& name, int in_channels, int out_channels,
                                 int kernel, int stride, int padding)
    : in_channels_(in_channels), out_channels_(out_channels), kernel_(kernel), stride_(stride), padding_(padding) {
  GD_CHECK(in_channels > 0 && out_channels > 0 && kernel > 0 && stride > 0 && padding >= 0 && padding < kernel,
           "conv_transpose2d sizes");
  // torch's ConvTranspose2d initialises with fan_in = weight.size(1) * K * K = Cout * K * K.
  const int fan_in = out_channels * kernel * kernel;
  weight_id_ = arena.declare(name + ".weight", {in_channels, out_channels, kernel, kernel}, fan_in);
  bias_id_ = arena.declare(name + ".bias", {out_channels}, fan_in);
}

void ConvTranspose2D::bind(ParameterArena& arena) {
  weight_ = arena.value(weight_id_);
  bias_ = arena.value(bias_id_);
  dweight_ = arena.grad(weight_id_);
  dbias_ = arena.grad(bias_id_);
}

ConvTransposeGeometry ConvTranspose2D::geometry(const Shape& in) const {
  GD_CHECK(in.c == in_channels_, "conv_transpose2d input channels");
  ConvTransposeGeometry g{in_channels_, in.h, in.w, out_channels_, kernel_, stride_, padding_};
  GD_CHECK(g.out_h() > 0 && g.out_w() > 0, "conv_transpose2d output would be empty");
  return g;
}

Shape ConvTranspose2D::output_shape(const Shape& in) const {
  auto g = geometry(in);
  return {in.n, out_channels_, g.out_h(), g.out_w()};
}

void ConvTranspose2D::ensure_workspaces(const ConvTransposeGeometry& g, int threads, int group, bool backward) {
  if (static_cast<int>(workspaces_.size()) < threads) workspaces_.resize(static_cast<std::size_t>(threads));
  const std::size_t cols = static_cast<std::size_t>(g.pixels()) * group;
  for (int t = 0; t < threads; ++t) {
    auto& ws = workspaces_[static_cast<std::size_t>(t)];
    ws.x.ensure(static_cast<std::size_t>(g.in_channels) * cols);
    ws.col.ensure(static_cast<std::size_t>(g.rows()) * cols);
    if (backward) ws.dx.ensure(static_cast<std::size_t>(g.in_channels) * cols);
  }
}

const kernels::TransposedPlan* ConvTranspose2D::direct_plan(const ConvTransposeGeometry& g) {
  if (kernels_ == ConvKernels::gemm || g.stride != 2) return nullptr;
  if (kernels_ == ConvKernels::direct && !kernels::avx512_compiled()) return nullptr;
  const kernels::TransposedPlan* p = nullptr;
  for (const auto& q : plans_)
    if (q.in_h == g.in_h && q.in_w == g.in_w) p = &q;
  if (!p) {
    plans_.push_back(kernels::make_transposed_plan(g.in_channels, g.in_h, g.in_w, g.out_channels, g.kernel, g.padding));
    p = &plans_.back();
  }
  // Narrow rows leave most of a vector idle; GEMM does better there (docs/nn-speed.md).
  if (kernels_ == ConvKernels::direct && p->lane_use() < 0.75) return nullptr;
  return p;
}

void ConvTranspose2D::forward_direct(const kernels::TransposedPlan& p, ConstTensor in, Tensor out, ThreadPool& pool) {
  const kernels::Isa isa = direct_isa(kernels_);
  float* wp = packed_w_.ensure(p.w_floats());
  kernels::pack_transposed_weights(p, weight_, wp);
  if (static_cast<int>(workspaces_.size()) < pool.size()) workspaces_.resize(static_cast<std::size_t>(pool.size()));
  for (auto& ws : workspaces_) {
    ws.xp.ensure(p.xp_floats());
    ws.scratch.ensure(p.scratch_floats());
  }
  pool.parallel_for(in.shape.n, 1, [&](int begin, int end, int thread) {
    auto& ws = workspaces_[static_cast<std::size_t>(thread)];
    for (int i = begin; i < end; ++i) {
      kernels::pad_transposed_input(p, in.sample(i), ws.xp.data());
      kernels::transposed_forward(p, isa, ws.xp.data(), wp, bias_, out.sample(i), ws.scratch.data());
    }
  });
}

void ConvTranspose2D::forward(ConstTensor in, Tensor out, ThreadPool& pool) {
  GD_CHECK(weight_ != nullptr, "conv_transpose2d used before bind()");
  const auto g = geometry(in.shape);
  GD_CHECK(out.shape == output_shape(in.shape), "conv_transpose2d output shape");
  const int n = in.shape.n;
  if (n == 0) return;
  if (const kernels::TransposedPlan* p = direct_plan(g)) {
    forward_direct(*p, in, out, pool);
    return;
  }
  const int group = group_size(g, n);
  ensure_workspaces(g, pool.size(), group, false);
  const int plane = g.out_h() * g.out_w();
  pool.parallel_for(n, group, [&](int begin, int end, int thread) {
    auto& ws = workspaces_[static_cast<std::size_t>(thread)];
    const int count = end - begin, ld = g.pixels() * count;
    const float* xg = group_input(g, in.sample(begin), count, ws.x.data());
    // col (Cout*K*K x ld) = W^T (Cout*K*K x Cin) X (Cin x ld)
    kernels::sgemm(true, false, g.rows(), ld, g.in_channels, weight_, g.rows(), xg, ld, 0.0f, ws.col.data(), ld);
    for (int s = 0; s < count; ++s) {
      float* y = out.sample(begin + s);
      for (int co = 0; co < out_channels_; ++co)
        std::fill(y + static_cast<std::size_t>(co) * plane, y + static_cast<std::size_t>(co + 1) * plane, bias_[co]);
      scatter(g, ws.col.data(), ld, s * g.pixels(), y);
    }
  });
}

void ConvTranspose2D::backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) {
  GD_CHECK(weight_ != nullptr, "conv_transpose2d used before bind()");
  const auto g = geometry(in.shape);
  GD_CHECK(dout.shape == output_shape(in.shape) && out.shape == dout.shape, "conv_transpose2d gradient shape");
  GD_CHECK(din.empty() || din.shape == in.shape, "conv_transpose2d input gradient shape");
  const int n = in.shape.n;
  if (n == 0) return;
  const int group = group_size(g, n), groups = (n + group - 1) / group;
  ensure_workspaces(g, pool.size(), group, true);
  const std::size_t wcount = static_cast<std::size_t>(g.in_channels) * g.rows();
  const int plane = g.out_h() * g.out_w(), P = g.pixels();
  // Per slot: the weight gradient (wcount floats), then the bias gradient (Cout).
  slot_grads_.run(pool, groups, wcount + out_channels_, [&](int g0, int g1, float* dw, int thread) {
    auto& ws = workspaces_[static_cast<std::size_t>(thread)];
    for (int k = g0; k < g1; ++k) {
      const int first = k * group, count = std::min(group, n - first), ld = P * count;
      for (int s = 0; s < count; ++s) {
        const float* dy = dout.sample(first + s);
        gather(g, dy, ws.col.data(), ld, s * P);
        for (int co = 0; co < out_channels_; ++co) {
          const float* row = dy + static_cast<std::size_t>(co) * plane;
          float sum = 0;
          for (int i = 0; i < plane; ++i) sum += row[i];
          dw[wcount + static_cast<std::size_t>(co)] += sum;
        }
      }
      const float* xg = group_input(g, in.sample(first), count, ws.x.data());
      // dW (Cin x rows) += X (Cin x ld) dcol^T (ld x rows)
      kernels::sgemm(false, true, g.in_channels, g.rows(), ld, xg, ld, ws.col.data(), ld, 1.0f, dw, g.rows());
      if (din.empty()) continue;
      // dX (Cin x ld) = W (Cin x rows) dcol (rows x ld)
      float* dxg = count == 1 ? din.sample(first) : ws.dx.data();
      kernels::sgemm(false, false, g.in_channels, ld, g.rows(), weight_, g.rows(), ws.col.data(), ld, 0.0f, dxg, ld);
      if (count > 1)
        for (int s = 0; s < count; ++s)
          for (int ci = 0; ci < g.in_channels; ++ci)
            std::memcpy(din.sample(first + s) + static_cast<std::size_t>(ci) * P,
                        dxg + static_cast<std::size_t>(ci) * ld + static_cast<std::size_t>(s) * P,
                        sizeof(float) * static_cast<std::size_t>(P));
    }
  });
  slot_grads_.reduce_into(dweight_, 0, wcount);
  slot_grads_.reduce_into(dbias_, wcount, static_cast<std::size_t>(out_channels_));
}

}  // namespace gd::nn
