#include "core/nn/parameters.hpp"

#include <algorithm>
#include <cstring>

#include "core/nn/check.hpp"

namespace gd::nn {

ParamId ParameterArena::declare(std::string name, std::vector<int> dims, int fan_in) {
  GD_CHECK(!allocated_, "declare() after allocate()");
  GD_CHECK(find(name) == nullptr, "parameter names must be unique");
  GD_CHECK(!dims.empty() && fan_in > 0, "a parameter needs dims and a fan-in");
  ParamInfo p;
  p.name = std::move(name);
  p.count = 1;
  for (int d : dims) {
    GD_CHECK(d > 0, "parameter dims must be positive");
    p.count *= static_cast<std::size_t>(d);
  }
  p.dims = std::move(dims);
  p.fan_in = fan_in;
  p.offset = floats_;
  floats_ += (p.count + 15) / 16 * 16;
  parameters_ += p.count;
  entries_.push_back(std::move(p));
  return {static_cast<int>(entries_.size()) - 1};
}

void ParameterArena::allocate() {
  GD_CHECK(!allocated_, "allocate() twice");
  values_.ensure(floats_);
  grads_.ensure(floats_);
  allocated_ = true;
}

const ParamInfo& ParameterArena::info(ParamId id) const {
  GD_CHECK(id.index >= 0 && id.index < static_cast<int>(entries_.size()), "unknown parameter id");
  return entries_[static_cast<std::size_t>(id.index)];
}

float* ParameterArena::value(ParamId id) {
  GD_CHECK(allocated_, "parameter view before allocate()");
  return values_.data() + info(id).offset;
}
const float* ParameterArena::value(ParamId id) const {
  GD_CHECK(allocated_, "parameter view before allocate()");
  return values_.data() + info(id).offset;
}
float* ParameterArena::grad(ParamId id) {
  GD_CHECK(allocated_, "gradient view before allocate()");
  return grads_.data() + info(id).offset;
}
const float* ParameterArena::grad(ParamId id) const {
  GD_CHECK(allocated_, "gradient view before allocate()");
  return grads_.data() + info(id).offset;
}

void ParameterArena::zero_grad() {
  if (allocated_) std::memset(grads_.data(), 0, floats_ * sizeof(float));
}

const ParamInfo* ParameterArena::find(std::string_view name) const {
  for (const auto& e : entries_)
    if (e.name == name) return &e;
  return nullptr;
}

ParamId ParameterArena::id_of(std::string_view name) const {
  for (std::size_t i = 0; i < entries_.size(); ++i)
    if (entries_[i].name == name) return {static_cast<int>(i)};
  return {};
}

}  // namespace gd::nn
