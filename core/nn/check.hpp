// Always-on checks for programmer errors in the NN engine (shape mismatches, API misuse). They stay
// in release builds: a wrong shape must stop with file:line, never compute garbage. User input is
// never checked with these (that is InputError's job).
#pragma once

#define GD_CHECK(cond, what)                                                \
  do {                                                                      \
    if (!(cond)) ::gd::nn::check_failed(__FILE__, __LINE__, #cond, (what)); \
  } while (0)

namespace gd::nn {

// Writes "file:line: check failed: cond (what)" to stderr and aborts.
[[noreturn]] void check_failed(const char* file, int line, const char* condition, const char* what);

}  // namespace gd::nn
