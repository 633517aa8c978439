// All parameters of a network in ONE arena and their gradients in a second arena with the same layout
// (llm.c style): layers get named views into them, the optimizer is one flat loop, and the model file
// stores each named tensor as one blob. Each tensor starts on a 64-byte boundary; the padding between
// tensors stays zero (and has zero gradient), so flat loops may run over it.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/nn/tensor.hpp"

namespace gd::nn {

struct ParamId {
  int index = -1;
};

struct ParamInfo {
  std::string name;        // "conv1.weight"
  std::vector<int> dims;   // torch layout: conv (Cout,Cin,KH,KW), dense (Out,In), bias (Out)
  std::size_t offset = 0;  // in floats from the arena start (a multiple of 16)
  std::size_t count = 0;   // product of dims
  int fan_in = 1;          // inputs per output unit, for initialisation
};

class ParameterArena {
 public:
  // Declares a tensor; only before allocate(). Names are unique.
  ParamId declare(std::string name, std::vector<int> dims, int fan_in);
  // Allocates values and gradients (zeroed). Views are valid from here on, also after a move.
  void allocate();
  bool allocated() const { return allocated_; }

  float* value(ParamId id);
  const float* value(ParamId id) const;
  float* grad(ParamId id);
  const float* grad(ParamId id) const;

  // The whole arenas, padding included (same length).
  std::span<float> values() { return {values_.data(), floats_}; }
  std::span<const float> values() const { return {values_.data(), floats_}; }
  std::span<float> grads() { return {grads_.data(), floats_}; }
  std::span<const float> grads() const { return {grads_.data(), floats_}; }

  // The one call that zeroes every gradient (once per optimizer step).
  void zero_grad();

  const std::vector<ParamInfo>& entries() const { return entries_; }
  const ParamInfo& info(ParamId id) const;
  // nullptr when absent.
  const ParamInfo* find(std::string_view name) const;
  ParamId id_of(std::string_view name) const;                  // index -1 when absent
  std::size_t parameter_count() const { return parameters_; }  // without padding

 private:
  std::vector<ParamInfo> entries_;
  FloatBuffer values_, grads_;
  std::size_t floats_ = 0, parameters_ = 0;
  bool allocated_ = false;
};

}  // namespace gd::nn
