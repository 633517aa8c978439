#include "core/nn/pad2d.hpp"

#include <algorithm>
#include <cstring>

#include "core/nn/check.hpp"

namespace gd::nn {

ZeroPad2D::ZeroPad2D(int padding) : pad_(padding) { GD_CHECK(padding >= 0, "padding must be >= 0"); }

void ZeroPad2D::forward(ConstTensor in, Tensor out, ThreadPool& pool) {
  GD_CHECK(out.shape == output_shape(in.shape), "zero_pad2d output shape");
  GD_CHECK(out.data != in.data, "zero_pad2d does not run in place");
  const int c = in.shape.c, h = in.shape.h, w = in.shape.w, pw = w + 2 * pad_, ph = h + 2 * pad_;
  pool.parallel_for(in.shape.n, 1, [&](int begin, int end, int) {
    for (int s = begin; s < end; ++s) {
      const float* x = in.sample(s);
      float* y = out.sample(s);
      for (int ch = 0; ch < c; ++ch) {
        float* plane = y + static_cast<std::size_t>(ch) * ph * pw;
        const float* src = x + static_cast<std::size_t>(ch) * h * w;
        std::fill(plane, plane + static_cast<std::size_t>(pad_) * pw, 0.0f);
        for (int i = 0; i < h; ++i) {
          float* row = plane + static_cast<std::size_t>(i + pad_) * pw;
          std::fill(row, row + pad_, 0.0f);
          std::memcpy(row + pad_, src + static_cast<std::size_t>(i) * w, sizeof(float) * static_cast<std::size_t>(w));
          std::fill(row + pad_ + w, row + pw, 0.0f);
        }
        std::fill(plane + static_cast<std::size_t>(h + pad_) * pw, plane + static_cast<std::size_t>(ph) * pw, 0.0f);
      }
    }
  });
}

void ZeroPad2D::backward(ConstTensor in, ConstTensor, ConstTensor dout, Tensor din, ThreadPool& pool) {
  if (din.empty()) return;
  GD_CHECK(dout.shape == output_shape(in.shape) && din.shape == in.shape, "zero_pad2d gradient shape");
  const int c = in.shape.c, h = in.shape.h, w = in.shape.w, pw = w + 2 * pad_, ph = h + 2 * pad_;
  pool.parallel_for(in.shape.n, 1, [&](int begin, int end, int) {
    for (int s = begin; s < end; ++s)
      for (int ch = 0; ch < c; ++ch)
        for (int i = 0; i < h; ++i)
          std::memcpy(din.sample(s) + (static_cast<std::size_t>(ch) * h + i) * w,
                      dout.sample(s) + (static_cast<std::size_t>(ch) * ph + i + pad_) * pw + pad_,
                      sizeof(float) * static_cast<std::size_t>(w));
  });
}

}  // namespace gd::nn
