#include "core/nn/concat.hpp"

#include <cstring>

#include "core/nn/check.hpp"

namespace gd::nn {

Shape ChannelConcat::output_shape(const Shape& a, const Shape& b) {
  GD_CHECK(a.n == b.n && a.h == b.h && a.w == b.w, "concat inputs must agree in N, H and W");
  return {a.n, a.c + b.c, a.h, a.w};
}

void ChannelConcat::forward(ConstTensor a, ConstTensor b, Tensor out, ThreadPool& pool) const {
  GD_CHECK(out.shape == output_shape(a.shape, b.shape), "concat output shape");
  const std::size_t na = a.shape.sample_size(), nb = b.shape.sample_size();
  pool.parallel_for(a.shape.n, 4, [&](int begin, int end, int) {
    for (int s = begin; s < end; ++s) {
      std::memcpy(out.sample(s), a.sample(s), sizeof(float) * na);
      std::memcpy(out.sample(s) + na, b.sample(s), sizeof(float) * nb);
    }
  });
}

void ChannelConcat::backward(ConstTensor dout, Tensor da, Tensor db, ThreadPool& pool) const {
  GD_CHECK(da.empty() || db.empty() || dout.shape == output_shape(da.shape, db.shape), "concat gradient shape");
  const int n = dout.shape.n;
  const std::size_t per = dout.shape.sample_size();
  const std::size_t na = !da.empty() ? da.shape.sample_size() : per - db.shape.sample_size();
  GD_CHECK(da.empty() || da.shape.n == n, "concat gradient batch");
  GD_CHECK(db.empty() || (db.shape.n == n && db.shape.sample_size() == per - na), "concat gradient batch");
  pool.parallel_for(n, 4, [&](int begin, int end, int) {
    for (int s = begin; s < end; ++s) {
      if (!da.empty()) std::memcpy(da.sample(s), dout.sample(s), sizeof(float) * na);
      if (!db.empty()) std::memcpy(db.sample(s), dout.sample(s) + na, sizeof(float) * (per - na));
    }
  });
}

}  // namespace gd::nn
