// Seconds on the steady clock, for intervals, timeouts and ETAs (never a date: its zero is arbitrary).
#pragma once
#include <chrono>

namespace gd {

inline double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace gd
