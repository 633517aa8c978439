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

}  // namespace gd
