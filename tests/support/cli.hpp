// Helpers of the tests that run the gazedrop binary: GAZEDROP_BIN is the one this test program
// was built with (tests/CMakeLists.txt).
#pragma once
#include <filesystem>
#include <string>

#include "tests/support/temp_dir.hpp"

namespace gd::test {

// Runs `gazedrop ARGS`; `env` goes before it (e.g. "GAZEDROP_TEST_X=1 ").
inline RunResult gazedrop(const std::string& args, const std::string& env = "") {
  return run(env + std::string(GAZEDROP_BIN) + " " + args);
}
// A path as one shell word.
inline std::string q(const std::filesystem::path& p) { return shell_quote(p.string()); }
inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace gd::test
