#include "core/nn/slot_reduction.hpp"

#include <algorithm>

#include "core/nn/check.hpp"

namespace gd::nn {

void SlotReduction::prepare(int groups, std::size_t floats) {
  GD_CHECK(groups > 0, "slot reduction over no groups");
  groups_ = groups;
  slots_ = std::min(groups, max_slots);
  floats_ = floats;
  if (static_cast<int>(buffers_.size()) < slots_) buffers_.resize(static_cast<std::size_t>(slots_));
  for (int s = 0; s < slots_; ++s) buffers_[static_cast<std::size_t>(s)].ensure(floats);
}

void SlotReduction::reduce_into(float* dst, std::size_t offset, std::size_t count) const {
  GD_CHECK(offset + count <= floats_, "slot reduction range");
  for (int slot = 0; slot < slots_; ++slot) {
    const float* src = buffers_[static_cast<std::size_t>(slot)].data() + offset;
    for (std::size_t i = 0; i < count; ++i) dst[i] += src[i];
  }
}

}  // namespace gd::nn
