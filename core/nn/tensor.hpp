// Tensors of the NN engine: (N,C,H,W) row-major float views over memory owned elsewhere, and the
// grow-only aligned buffers that own activations and workspaces (allocation is expensive on our
// machines, so a buffer is sized once and reused; see docs/nn-speed.md).
#pragma once
#include <cstddef>
#include <memory>
#include <string>

namespace gd::nn {

struct Shape {
  int n = 1, c = 1, h = 1, w = 1;

  std::size_t sample_size() const { return static_cast<std::size_t>(c) * h * w; }
  std::size_t size() const { return static_cast<std::size_t>(n) * sample_size(); }
  Shape with_n(int batch) const { return {batch, c, h, w}; }
  bool operator==(const Shape&) const = default;
  std::string str() const;  // "(2,24,31,98)"
};

// A non-owning view. Sample i occupies [i*sample_size, (i+1)*sample_size).
struct Tensor {
  float* data = nullptr;
  Shape shape;

  std::size_t size() const { return shape.size(); }
  float* sample(int i) const { return data + static_cast<std::size_t>(i) * shape.sample_size(); }
  Tensor first(int rows) const;    // the first `rows` samples
  Tensor reshaped(Shape s) const;  // same element count, new shape
  bool empty() const { return data == nullptr; }
};

struct ConstTensor {
  const float* data = nullptr;
  Shape shape;

  ConstTensor() = default;
  ConstTensor(const float* d, Shape s) : data(d), shape(s) {}
  ConstTensor(const Tensor& t) : data(t.data), shape(t.shape) {}  // NOLINT: a view converts freely

  std::size_t size() const { return shape.size(); }
  const float* sample(int i) const { return data + static_cast<std::size_t>(i) * shape.sample_size(); }
  ConstTensor first(int rows) const;
  ConstTensor reshaped(Shape s) const;
  bool empty() const { return data == nullptr; }
};

// 64-byte-aligned float storage that only grows. `ensure(n)` allocates (zeroed) only when n exceeds
// the capacity; the old contents are then discarded. Moving keeps the memory (views stay valid).
class FloatBuffer {
 public:
  FloatBuffer() = default;
  explicit FloatBuffer(std::size_t n) { ensure(n); }

  float* ensure(std::size_t n);
  Tensor tensor(Shape s) { return {ensure(s.size()), s}; }
  float* data() { return data_.get(); }
  const float* data() const { return data_.get(); }
  std::size_t capacity() const { return capacity_; }

 private:
  struct Free {
    void operator()(float* p) const;
  };
  std::unique_ptr<float[], Free> data_;
  std::size_t capacity_ = 0;
};

}  // namespace gd::nn
