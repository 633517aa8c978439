#include "core/util/format.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace gd {

template <class T>
static std::string shortest_impl(T v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string shortest(double v) { return shortest_impl(v); }
std::string shortest(float v) { return shortest_impl(v); }

std::string fixed(double v, int decimals) {
  if (std::isnan(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds)) return "?";
  const int t = static_cast<int>(std::lround(seconds));
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%d:%02d:%02d", t / 3600, t / 60 % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%d:%02d", t / 60, t % 60);
  return buf;
}

}  // namespace gd
