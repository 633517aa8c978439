#include "core/nn/conv2d.hpp"

#include <algorithm>

#include "core/nn/check.hpp"
#include "core/nn/kernels/gemm.hpp"

namespace gd::nn {

Conv2D::Conv2D(ParameterArena& arena, const std::string& name, int in_channels, int out_channels, int kernel,
               int stride)
    : in_channels_(in_channels), out_channels_(out_channels), kernel_(kernel), stride_(stride) {
  GD_CHECK(in_channels > 0 && out_channels > 0 && kernel > 0 && stride > 0, "conv2d sizes must be positive");
  const int fan_in = in_channels * kernel * kernel;
  weight_id_ = arena.declare(name + ".weight", {out_channels, in_channels, kernel, kernel}, fan_in);
  bias_id_ = arena.declare(name + ".bias", {out_channels}, fan_in);
}

void Conv2D::bind(ParameterArena& arena) {
  weight_ = arena.value(weight_id_);
  bias_ = arena.value(bias_id_);
  dweight_ = arena.grad(weight_id_);
  dbias_ = arena.grad(bias_id_);
}

kernels::ConvGeometry Conv2D::geometry(const Shape& in) const {
  GD_CHECK(in.c == in_channels_, "conv2d input channels");
  GD_CHECK(in.h >= kernel_ && in.w >= kernel_, "conv2d input smaller than the kernel");
  return {in_channels_, in.h, in.w, out_channels_, kernel_, stride_};
}

Shape Conv2D::output_shape(const Shape& in) const {
  auto g = geometry(in);
  return {in.n, out_channels_, g.out_h(), g.out_w()};
}

int Conv2D::group_size(const kernels::ConvGeometry& g, int batch) const {
  return kernels::gemm_group_size(g.pixels(), batch);
}

void Conv2D::ensure_workspaces(const kernels::ConvGeometry& g, int threads, int group, bool backward) {
  if (static_cast<int>(workspaces_.size()) < threads) workspaces_.resize(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) {
    auto& ws = workspaces_[static_cast<std::size_t>(t)];
    ws.col.ensure(static_cast<std::size_t>(kernels::conv_col_floats(g, group)));
    ws.tmp.ensure(static_cast<std::size_t>(std::max(1L, kernels::conv_tmp_floats(g, group))));
    if (backward) ws.dcol.ensure(static_cast<std::size_t>(kernels::conv_col_floats(g, group)));
  }
}

void Conv2D::forward(ConstTensor in, Tensor out, ThreadPool& pool) {
  GD_CHECK(weight_ != nullptr, "conv2d used before bind()");
  const auto g = geometry(in.shape);
  GD_CHECK(out.shape == output_shape(in.shape), "conv2d output shape");
  const int n = in.shape.n;
  if (n == 0) return;
  if (kernels_ != ConvKernels::gemm) {
    forward_direct_rows(in, {}, nullptr, out, pool);
    return;
  }
  const int group = group_size(g, n);
  ensure_workspaces(g, pool.size(), group, false);
  pool.parallel_for(n, group, [&](int begin, int end, int thread) {
    auto& ws = workspaces_[static_cast<std::size_t>(thread)];
    kernels::conv2d_forward_group(g, in.sample(begin), end - begin, weight_, bias_, out.sample(begin), ws.col.data(),
                                  ws.tmp.data());
    if (fused_relu_) {
      float* y = out.sample(begin);
      const std::size_t count = static_cast<std::size_t>(end - begin) * g.out_size();
      for (std::size_t i = 0; i < count; ++i) y[i] = std::max(0.0f, y[i]);
    }
  });
}

void Conv2D::backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) {
  GD_CHECK(weight_ != nullptr, "conv2d used before bind()");
  const auto g = geometry(in.shape);
  GD_CHECK(dout.shape == output_shape(in.shape) && out.shape == dout.shape, "conv2d gradient shape");
  GD_CHECK(din.empty() || din.shape == in.shape, "conv2d input gradient shape");
  const int n = in.shape.n;
  if (n == 0) return;
  if (kernels_ != ConvKernels::gemm) {
    backward_direct(in, nullptr, dout, din, pool);
    return;
  }
  const int group = group_size(g, n), groups = (n + group - 1) / group;
  ensure_workspaces(g, pool.size(), group, true);
  const std::size_t wcount = static_cast<std::size_t>(out_channels_) * g.patch();
  // Per slot: the weight gradient (wcount floats), then the bias gradient (Cout).
  slot_grads_.run(pool, groups, wcount + out_channels_, [&](int g0, int g1, float* dw, int thread) {
    auto& ws = workspaces_[static_cast<std::size_t>(thread)];
    for (int k = g0; k < g1; ++k) {
      const int s = k * group, count = std::min(group, n - s);
      kernels::conv2d_backward_group(g, in.sample(s), dout.sample(s), count, weight_, dw, dw + wcount,
                                     din.empty() ? nullptr : din.sample(s), ws.col.data(), ws.tmp.data(),
                                     ws.dcol.data());
    }
  });
  slot_grads_.reduce_into(dweight_, 0, wcount);
  slot_grads_.reduce_into(dbias_, wcount, static_cast<std::size_t>(out_channels_));
}

}  // namespace gd::nn
