// Number formatting that round-trips and is the same on every machine (files and messages).
#pragma once
#include <string>

namespace gd {

// The shortest decimal that parses back to exactly `v` ("0.1", "1e-07", "nan").
std::string shortest(double v);
std::string shortest(float v);
// Fixed decimals for people ("12.35"); "n/a" for NaN.
std::string fixed(double v, int decimals);
// A duration for people: "m:ss", "h:mm:ss" from an hour on; "?" when not finite.
std::string format_duration(double seconds);

}  // namespace gd
