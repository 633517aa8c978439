// Conv2D's direct-kernel path (kernels/conv_direct): plans per geometry, packed weights, the per-thread
// phase-split inputs, and the batch-parallel loops. Kept apart from conv2d.cpp (the layer and its
// im2col + GEMM path) so that the layer file stays small.
#include <algorithm>
#include <cstring>

#include "core/nn/check.hpp"
#include "core/nn/conv2d.hpp"

namespace gd::nn {

namespace {
// Samples per weight-gradient call: as many as keep their phase-split inputs and padded output
// gradients within about 768 KiB (the 1 MiB L2 of the reference machine, docs/nn-speed.md), at most 32 (small layers:
// the weight-gradient kernel reduces its registers once per call, so it wants many pixels per call).
// The batch is then cut into a multiple of 4 groups of equal size, so that 1, 2 or 4 threads get
// equal shares (64 samples in groups of at most 22 were 3 groups, 2 on one thread and 1 on the
// other). A function of the batch and the plan only, never of the thread count.
int direct_group(const kernels::DirectPlan& p, int batch) {
  const std::size_t per = p.xph_floats() + p.dyb_floats();
  const int fits = static_cast<int>(std::clamp<std::size_t>((192u * 1024u) / std::max<std::size_t>(per, 1), 1, 32));
  const int groups = (batch + fits - 1) / fits;
  const int shares = std::min(batch, (groups + 3) / 4 * 4);
  return std::max(1, (batch + shares - 1) / shares);
}
// sum of x[0..n) in 16 interleaved partial sums (a plain float sum is one dependency chain that the
// compiler may not vectorise; this one it does, and the order is fixed).
float sum_floats(const float* x, int n) {
  float part[16] = {};
  int i = 0;
  for (; i + 16 <= n; i += 16)
    for (int l = 0; l < 16; ++l) part[l] += x[i + l];
  for (int l = 0; i < n; ++i, ++l) part[l] += x[i];
  float sum = 0;
  for (float v : part) sum += v;
  return sum;
}
bool same(const kernels::ConvGeometry& a, const kernels::ConvGeometry& b) {
  return a.in_channels == b.in_channels && a.in_h == b.in_h && a.in_w == b.in_w && a.out_channels == b.out_channels &&
         a.kernel == b.kernel && a.stride == b.stride;
}
}  // namespace

const kernels::DirectPlan& Conv2D::plan(const kernels::ConvGeometry& g) {
  for (const auto& p : plans_)
    if (same(p.g, g)) return p;
  plans_.push_back(kernels::make_direct_plan(g));
  return plans_.back();
}

const kernels::DirectPlan* Conv2D::pair_plan(const kernels::ConvGeometry& g, bool input_gradient) {
  kernels::ConvGeometry g2 = g;
  g2.in_w = 2 * kernels::pair_width(g.in_w, g.stride);
  auto vectors = [&](const kernels::ConvGeometry& q) {
    const int cols = input_gradient ? (q.in_w + q.stride - 1) / q.stride : q.out_w();
    return (cols + 15) / 16;
  };
  // A stride-2 input gradient merges the pair's rows straight into each sample's (no copy of the
  // pair), so any saved vector counts there (conv2: 7 instead of 8).
  const bool merged = input_gradient && g.stride == 2;
  if (merged ? vectors(g2) >= 2 * vectors(g) : 5 * vectors(g2) > 4 * 2 * vectors(g)) return nullptr;
  return &plan(g2);
}

void Conv2D::forward_direct_rows(ConstTensor in, std::span<const int> inputs, const ConstTensor* masks, Tensor out,
                                 ThreadPool& pool) {
  const kernels::Isa isa = direct_isa();
  const int rows = out.shape.n;
  const kernels::ConvGeometry g = geometry(in.shape);
  const kernels::DirectPlan& p = plan(g);
  const kernels::DirectPlan* p2 = rows >= 2 ? pair_plan(g) : nullptr;
  const kernels::DirectPlan& used = p2 ? *p2 : p;
  FloatBuffer& packed = p2 ? packed_pair_w_ : packed_w_;
  float* wf = packed.ensure(std::max(used.wf_floats(), used.wx_floats()));
  kernels::pack_forward_weights(used, weight_, wf);
  const int wp = kernels::pair_width(g.in_w, g.stride), oh = g.out_h(), ow = g.out_w();
  if (static_cast<int>(workspaces_.size()) < pool.size()) workspaces_.resize(static_cast<std::size_t>(pool.size()));
  for (auto& ws : workspaces_) {
    if (p2) {
      ws.pair_xph.ensure(p2->xph_floats());
      ws.pair_row.ensure(static_cast<std::size_t>(2 * wp));
      ws.pair_out.ensure(static_cast<std::size_t>(out_channels_) * oh * p2->g.out_w());
    } else {
      ws.xph.ensure(p.xph_floats());
      if (masks) ws.masked_row.ensure(static_cast<std::size_t>(g.in_w));
    }
  }
  auto x_of = [&](int r) {
    const int i = inputs.empty() ? r : inputs[static_cast<std::size_t>(r)];
    GD_CHECK(i >= 0 && i < in.shape.n, "conv2d input row index");
    return in.sample(i);
  };
  auto m_of = [&](int r) -> const float* { return masks ? masks->sample(r) : nullptr; };
  if (p2) {
    // Two samples per task, side by side in one input row (kernels::split_phases_pair).
    const int ow2 = p2->g.out_w(), shift = wp / g.stride;
    pool.parallel_for((rows + 1) / 2, 1, [&](int begin, int end, int thread) {
      auto& ws = workspaces_[static_cast<std::size_t>(thread)];
      for (int k = begin; k < end; ++k) {
        const int ra = 2 * k, rb = 2 * k + 1;
        const bool two = rb < rows;
        kernels::split_phases_pair(*p2, g.in_w, x_of(ra), m_of(ra), two ? x_of(rb) : nullptr, two ? m_of(rb) : nullptr,
                                   ws.pair_xph.data(), ws.pair_row.data());
        kernels::direct_forward(*p2, isa, ws.pair_xph.data(), wf, bias_, fused_relu_, ws.pair_out.data());
        for (int side = 0; side < (two ? 2 : 1); ++side) {
          float* y = out.sample(side == 0 ? ra : rb);
          for (int row = 0; row < out_channels_ * oh; ++row)
            std::memcpy(y + static_cast<long>(row) * ow,
                        ws.pair_out.data() + static_cast<long>(row) * ow2 + side * shift,
                        sizeof(float) * static_cast<std::size_t>(ow));
        }
      }
    });
    return;
  }
  // A sample per task: its phase-split input stays in the thread's cache. (Splitting one sample over
  // the threads by channel block measured slower at batch 1 than one thread: 0.49 vs 0.38 ms, the
  // pool's hand-offs cost more than a layer's work.)
  pool.parallel_for(rows, 1, [&](int begin, int end, int thread) {
    auto& ws = workspaces_[static_cast<std::size_t>(thread)];
    for (int r = begin; r < end; ++r) {
      if (masks)
        kernels::split_phases_masked(p, x_of(r), m_of(r), ws.xph.data(), ws.masked_row.data());
      else
        kernels::split_phases(p, x_of(r), ws.xph.data());
      kernels::direct_forward(p, isa, ws.xph.data(), wf, bias_, fused_relu_, out.sample(r));
    }
  });
}

void Conv2D::forward_masked(ConstTensor in, std::span<const int> inputs, ConstTensor masks, Tensor out,
                            ThreadPool& pool) {
  GD_CHECK(weight_ != nullptr, "conv2d used before bind()");
  GD_CHECK(kernels_ != ConvKernels::gemm, "conv2d forward_masked needs the direct kernels");
  const int rows = masks.shape.n;
  GD_CHECK(inputs.empty() ? rows == in.shape.n : inputs.size() == static_cast<std::size_t>(rows),
           "conv2d forward_masked: one input index per mask");
  GD_CHECK(masks.shape == (Shape{rows, 1, in.shape.h, in.shape.w}), "conv2d mask shape (rows,1,H,W)");
  GD_CHECK(out.shape == output_shape(in.shape.with_n(rows)), "conv2d output shape");
  if (rows == 0) return;
  forward_direct_rows(in, inputs, &masks, out, pool);
}

void Conv2D::backward_masked(ConstTensor in, ConstTensor masks, ConstTensor dout, Tensor din, ThreadPool& pool) {
  GD_CHECK(weight_ != nullptr, "conv2d used before bind()");
  GD_CHECK(kernels_ != ConvKernels::gemm, "conv2d backward_masked needs the direct kernels");
  GD_CHECK(masks.shape == (Shape{in.shape.n, 1, in.shape.h, in.shape.w}), "conv2d mask shape (N,1,H,W)");
  GD_CHECK(dout.shape == output_shape(in.shape), "conv2d gradient shape");
  GD_CHECK(din.empty() || din.shape == in.shape, "conv2d input gradient shape");
  if (in.shape.n == 0) return;
  backward_direct(in, &masks, dout, din, pool);
}

void Conv2D::backward_input(ConstTensor in, ConstTensor dout, Tensor din, ThreadPool& pool) {
  GD_CHECK(weight_ != nullptr, "conv2d used before bind()");
  GD_CHECK(dout.shape == output_shape(in.shape), "conv2d gradient shape");
  GD_CHECK(din.shape == in.shape, "conv2d input gradient shape");
  if (kernels_ == ConvKernels::gemm) {
    backward(in, dout, dout, din, pool);
    return;
  }
  const int n = in.shape.n;
  if (n == 0) return;
  const kernels::Isa isa = direct_isa();
  const DxPlan x = prepare_input_gradient(plan(geometry(in.shape)), n, pool);
  const int step = x.p2 ? 2 : 1;  // a task per pair of samples, or per sample
  pool.parallel_for((n + step - 1) / step, 1, [&](int begin, int end, int thread) {
    const int first = begin * step;
    input_gradients(x, isa, dout, first, std::min(n, end * step) - first, din,
                    workspaces_[static_cast<std::size_t>(thread)]);
  });
}

Conv2D::DxPlan Conv2D::prepare_input_gradient(const kernels::DirectPlan& p, int n, ThreadPool& pool) {
  DxPlan x{&p, n >= 2 ? pair_plan(p.g, true) : nullptr, nullptr, nullptr};
  float* wx = packed_w_.ensure(std::max(p.wf_floats(), p.wx_floats()));
  kernels::pack_dx_weights(p, weight_, wx);
  x.wx = wx;
  if (x.p2) {
    float* wx2 = packed_pair_dx_.ensure(x.p2->wx_floats());
    kernels::pack_dx_weights(*x.p2, weight_, wx2);
    x.wx2 = wx2;
  }
  if (static_cast<int>(workspaces_.size()) < pool.size()) workspaces_.resize(static_cast<std::size_t>(pool.size()));
  for (auto& ws : workspaces_) {
    ws.dyp.ensure(p.dyp_floats());
    ws.scratch.ensure(std::max(p.scratch_floats(), x.p2 ? x.p2->scratch_floats() : 0));
    if (x.p2) ws.pair_dyp.ensure(x.p2->dyp_floats());
  }
  return x;
}

void Conv2D::input_gradients(const DxPlan& x, kernels::Isa isa, ConstTensor dout, int first, int count, Tensor din,
                             Workspace& ws) {
  const kernels::DirectPlan& p = *x.p;
  int i = first;
  const int end = first + count;
  for (; x.p2 && i + 1 < end; i += 2) {
    kernels::pad_output_gradient_pair(*x.p2, p.g.out_w(), dout.sample(i), dout.sample(i + 1), ws.pair_dyp.data());
    kernels::direct_backward_input_pair(*x.p2, isa, ws.pair_dyp.data(), x.wx2, p.g.in_w, din.sample(i),
                                        din.sample(i + 1), ws.scratch.data());
  }
  for (; i < end; ++i) {
    kernels::pad_output_gradient(p, dout.sample(i), ws.dyp.data());
    kernels::direct_backward_input(p, isa, ws.dyp.data(), x.wx, din.sample(i), ws.scratch.data());
  }
}

void Conv2D::backward_direct(ConstTensor in, const ConstTensor* masks, ConstTensor dout, Tensor din, ThreadPool& pool) {
  const kernels::Isa isa = direct_isa();
  const kernels::DirectPlan& p = plan(geometry(in.shape));
  const int n = in.shape.n, group = direct_group(p, n), groups = (n + group - 1) / group;
  const DxPlan x = din.empty() ? DxPlan{} : prepare_input_gradient(p, n, pool);
  if (static_cast<int>(workspaces_.size()) < pool.size()) workspaces_.resize(static_cast<std::size_t>(pool.size()));
  for (auto& ws : workspaces_) {
    ws.xph.ensure(p.xph_floats() * static_cast<std::size_t>(group));
    ws.dyb.ensure(p.dyb_floats() * static_cast<std::size_t>(group));
    if (masks) ws.masked_row.ensure(static_cast<std::size_t>(in.shape.w));
  }
  const std::size_t wcount = static_cast<std::size_t>(out_channels_) * p.g.patch();
  const int pixels = p.g.pixels();
  // Per slot: the weight gradient (wcount floats), then the bias gradient (Cout).
  slot_grads_.run(pool, groups, wcount + out_channels_, [&](int g0, int g1, float* dw, int thread) {
    auto& ws = workspaces_[static_cast<std::size_t>(thread)];
    float* db = dw + wcount;
    int pending = -1;
    for (int k = g0; k < g1; ++k) {
      const int s0 = k * group, count = std::min(group, n - s0);
      for (int i = 0; i < count; ++i) {
        float* xph = ws.xph.data() + p.xph_floats() * static_cast<std::size_t>(i);
        if (masks)
          kernels::split_phases_masked(p, in.sample(s0 + i), masks->sample(s0 + i), xph, ws.masked_row.data());
        else
          kernels::split_phases(p, in.sample(s0 + i), xph);
        kernels::block_output_gradient(p, dout.sample(s0 + i),
                                       ws.dyb.data() + p.dyb_floats() * static_cast<std::size_t>(i));
        const float* dy = dout.sample(s0 + i);
        for (int c = 0; c < out_channels_; ++c) db[c] += sum_floats(dy + static_cast<long>(c) * pixels, pixels);
      }
      kernels::direct_backward_weights(p, isa, ws.xph.data(), ws.dyb.data(), count, dw);
      if (!x.p) continue;
      // The samples since the one left waiting, if any; with groups of one sample a slot's even
      // group waits for the next, so that the two pair up.
      const int first = pending >= 0 ? pending : s0;
      int end = s0 + count;
      pending = -1;
      if (x.p2 && group == 1 && (end - first) % 2 == 1 && k + 1 < g1) pending = --end;
      input_gradients(x, isa, dout, first, end - first, din, ws);
    }
  });
  slot_grads_.reduce_into(dweight_, 0, wcount);
  slot_grads_.reduce_into(dbias_, wcount, static_cast<std::size_t>(out_channels_));
}

}  // namespace gd::nn
