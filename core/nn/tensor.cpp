#include "core/nn/tensor.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "core/nn/check.hpp"

namespace gd::nn {

void check_failed(const char* file, int line, const char* condition, const char* what) {
  std::fprintf(stderr, "%s:%d: check failed: %s (%s)\n", file, line, condition, what);
  std::abort();
}

std::string Shape::str() const {
  return "(" + std::to_string(n) + "," + std::to_string(c) + "," + std::to_string(h) + "," + std::to_string(w) + ")";
}

Tensor Tensor::first(int rows) const {
  GD_CHECK(rows >= 0 && rows <= shape.n, "first(rows) beyond the batch");
  return {data, shape.with_n(rows)};
}

Tensor Tensor::reshaped(Shape s) const {
  GD_CHECK(s.size() == shape.size(), "reshape must keep the element count");
  return {data, s};
}

ConstTensor ConstTensor::first(int rows) const {
  GD_CHECK(rows >= 0 && rows <= shape.n, "first(rows) beyond the batch");
  return {data, shape.with_n(rows)};
}

ConstTensor ConstTensor::reshaped(Shape s) const {
  GD_CHECK(s.size() == shape.size(), "reshape must keep the element count");
  return {data, s};
}

void FloatBuffer::Free::operator()(float* p) const { std::free(p); }

float* FloatBuffer::ensure(std::size_t n) {
  if (n <= capacity_ && data_) return data_.get();
  // Round up to whole 64-byte lines so that vector kernels may read the last line in full.
  std::size_t bytes = ((std::max<std::size_t>(n, 1) * sizeof(float) + 63) / 64) * 64;
  // A large buffer (activations, gradients of a batch) goes on transparent huge pages where the
  // kernel offers them (madvise mode): its first touch then faults once per 2 MB instead of once per
  // 4 KB, and a page fault is expensive in a virtual machine (most of a training run's first
  // epoch's page faults were these).
  constexpr std::size_t huge = std::size_t{2} << 20;
  const bool large = bytes >= huge;
  if (large) bytes = (bytes + huge - 1) / huge * huge;
  void* p = std::aligned_alloc(large ? huge : 64, bytes);
  if (!p) throw std::bad_alloc();
  if (large) ::madvise(p, bytes, MADV_HUGEPAGE);  // advice only: without THP nothing changes
  std::memset(p, 0, bytes);
  data_.reset(static_cast<float*>(p));
  capacity_ = bytes / sizeof(float);
  return data_.get();
}

}  // namespace gd::nn
