// How much longer a test may wait or take in this build. Instrumented code (ASan + UBSan,
// -DGAZEDROP_SANITIZE=ON) runs several times slower than Release, and so do the children the tests
// start, so every time budget of a test is multiplied by time_scale(): budgets stay tight in Release
// and fit the sanitizer run (docs/testing.md). GAZEDROP_TEST_TIME_SCALE overrides it (a slow machine).
#pragma once
#include <cstdlib>
#include <string>

namespace gd::test {

inline double time_scale() {
  if (const char* s = std::getenv("GAZEDROP_TEST_TIME_SCALE")) {
    char* end = nullptr;
    const double v = std::strtod(s, &end);
    if (end != s && v >= 1) return v;
  }
#ifdef GAZEDROP_SANITIZED
  return 6;
#else
  return 1;
#endif
}

// A budget of `seconds` in Release, scaled for this build.
inline double budget(double seconds) { return seconds * time_scale(); }

// True in the ASan + UBSan build, where floating-point results may differ in their last bits (the
// instrumented code is compiled without some of the optimiser's contractions).
inline constexpr bool sanitized_build =
#ifdef GAZEDROP_SANITIZED
    true;
#else
    false;
#endif

}  // namespace gd::test
