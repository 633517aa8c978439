// Short names for the segment kinds in the label tests' tables.
#pragma once
#include "core/labels/segments.hpp"

namespace gd::test {
inline constexpr SegmentKind OT = SegmentKind::overtake, EX = SegmentKind::exclude;
}  // namespace gd::test
