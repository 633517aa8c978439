// A JSON file read for validation: parse errors with line and column, typed field access that records
// `file:line: field: expected ..., found ...` problems (the line of a key is found in the text).
#pragma once
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/util/problem.hpp"

namespace gd {

std::string json_type_name(const nlohmann::json& j);

class JsonFile {
 public:
  // Records a problem (missing file, parse error with line, not an object) and returns !ok() on failure.
  static JsonFile read(const std::filesystem::path& path, Problems& problems);
  static JsonFile parse(std::string text, std::string display_path, Problems& problems);

  bool ok() const { return ok_; }
  const std::string& path() const { return path_; }
  const nlohmann::json& json() const { return json_; }
  // The 1-based line where "key" first appears in the text; 0 when not found.
  long line_of(const std::string& key) const;

  // Top-level fields; a missing required field or a wrong type is recorded and a default returned.
  std::string string_field(const std::string& key, bool required, const std::string& fallback = "");
  // A finite number >= min (> min unless min_inclusive) and <= max.
  double number_field(const std::string& key, bool required, double min, bool min_inclusive = true, double fallback = 0,
                      double max = HUGE_VAL);
  // An integer in [min, max], checked before any narrowing (4294967297 is not 1, 2^31 is not negative).
  long long integer_field(const std::string& key, bool required, long long min, long long max, long long fallback = 0);

 private:
  bool present(const std::string& key, bool required, const char* expected);
  std::string path_, text_;
  nlohmann::json json_;
  Problems* problems_ = nullptr;
  bool ok_ = false;
};

}  // namespace gd
