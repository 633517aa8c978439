#include "core/nn/tensor.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "core/nn/check.hpp"
#include "core/util/huge_pages.hpp"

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
  // A large buffer (a batch's activations, gradients) goes on huge pages (core/util/huge_pages.hpp):
  // most of a training run's page faults were the first touches of these.
  const bool large = bytes >= huge_page_bytes;
  if (large) bytes = (bytes + huge_page_bytes - 1) / huge_page_bytes * huge_page_bytes;
  void* p = std::aligned_alloc(large ? huge_page_bytes : 64, bytes);
  if (!p) throw std::bad_alloc();
  if (large) advise_huge_pages(p, bytes);
  std::memset(p, 0, bytes);
  data_.reset(static_cast<float*>(p));
  capacity_ = bytes / sizeof(float);
  return data_.get();
}

}  // namespace gd::nn
