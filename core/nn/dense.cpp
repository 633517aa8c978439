#include "core/nn/dense.hpp"

#include "core/nn/check.hpp"
#include "core/nn/kernels/gemm.hpp"

namespace gd::nn {

// Rows of the batch (or of W for dW) per task: fixed, so that every row's arithmetic is the same
// whatever the thread count.
static constexpr int rows_per_task = 16;

Dense::Dense(ParameterArena& arena, const std::string& name, int in_features, int out_features)
    : in_(in_features), out_(out_features) {
  GD_CHECK(in_features > 0 && out_features > 0, "dense sizes must be positive");
  weight_id_ = arena.declare(name + ".weight", {out_features, in_features}, in_features);
  bias_id_ = arena.declare(name + ".bias", {out_features}, in_features);
}

void Dense::bind(ParameterArena& arena) {
  weight_ = arena.value(weight_id_);
  bias_ = arena.value(bias_id_);
  dweight_ = arena.grad(weight_id_);
  dbias_ = arena.grad(bias_id_);
}

Shape Dense::output_shape(const Shape& in) const {
  GD_CHECK(static_cast<int>(in.sample_size()) == in_, "dense input features");
  return {in.n, out_, 1, 1};
}

void Dense::forward(ConstTensor in, Tensor out, ThreadPool& pool) {
  GD_CHECK(weight_ != nullptr, "dense used before bind()");
  GD_CHECK(out.shape == output_shape(in.shape), "dense output shape");
  pool.parallel_for(in.shape.n, rows_per_task, [&](int begin, int end, int) {
    float* y = out.sample(begin);
    for (int i = begin; i < end; ++i)
      for (int o = 0; o < out_; ++o) out.sample(i)[o] = bias_[o];
    kernels::sgemm(false, true, end - begin, out_, in_, in.sample(begin), in_, weight_, in_, 1.0f, y, out_);
  });
}

void Dense::backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) {
  GD_CHECK(weight_ != nullptr, "dense used before bind()");
  GD_CHECK(dout.shape == output_shape(in.shape) && out.shape == dout.shape, "dense gradient shape");
  GD_CHECK(din.empty() || din.shape.size() == in.shape.size(), "dense input gradient shape");
  const int n = in.shape.n;
  // dW[o0:o1] (rows x In) += dY[:, o0:o1]^T (rows x N) X (N x In); db[o] += sum_i dY[i][o].
  pool.parallel_for(out_, rows_per_task, [&](int o0, int o1, int) {
    kernels::sgemm(true, false, o1 - o0, in_, n, dout.data + o0, out_, in.data, in_, 1.0f,
                   dweight_ + static_cast<long>(o0) * in_, in_);
    for (int i = 0; i < n; ++i)
      for (int o = o0; o < o1; ++o) dbias_[o] += dout.sample(i)[o];
  });
  if (din.empty()) return;
  // dX[b:e] (rows x In) = dY[b:e] (rows x Out) W (Out x In)
  pool.parallel_for(n, rows_per_task, [&](int begin, int end, int) {
    kernels::sgemm(false, false, end - begin, in_, out_, dout.sample(begin), out_, weight_, in_, 0.0f,
                   din.sample(begin), in_);
  });
}

}  // namespace gd::nn
