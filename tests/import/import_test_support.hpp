// Helpers of the importer tests: the committed fixtures, variants of them written to a temp folder,
// and the message of a refused input.
#pragma once
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "core/import/gaze_import.hpp"
#include "core/util/problem.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"

namespace gd::test {

inline std::string fixture_path(const std::string& name) { return std::string(GAZEDROP_TESTDATA) + "/import/" + name; }
inline std::string fixture_text(const std::string& name) { return read_text(fixture_path(name)); }

// Writes `text` as `name` in the temp folder and returns its path.
inline std::string write_variant(const TempDir& tmp, const std::string& name, const std::string& text) {
  write_text(tmp / name, text);
  return (tmp / name).string();
}

inline std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += to.size())
    s.replace(pos, from.size(), to);
  return s;
}

// The message of the InputError that `body` throws; fails the test when it throws none.
inline std::string refusal(const std::function<void()>& body) {
  try {
    body();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return "";
}

inline RawGaze read_fixture(GazeFormat f, const std::string& path, ImportReport& report, GazeReadOptions o = {}) {
  return read_gaze_file(f, path, o, report);
}

}  // namespace gd::test
