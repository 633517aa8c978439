#include "core/util/json_file.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "core/util/json_parse.hpp"

namespace gd {

std::string json_type_name(const nlohmann::json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  return "an object";
}

JsonFile JsonFile::read(const std::filesystem::path& path, Problems& problems) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const InputError& e) {
    problems.append(e.problems());
    JsonFile f;
    f.path_ = path.string();
    f.problems_ = &problems;
    return f;
  }
  return parse(std::move(text), path.string(), problems);
}

JsonFile JsonFile::parse(std::string text, std::string display_path, Problems& problems) {
  JsonFile f;
  f.path_ = std::move(display_path);
  f.text_ = std::move(text);
  f.problems_ = &problems;
  auto parsed = parse_json(f.text_, f.path_, problems);
  if (!parsed) return f;
  f.json_ = std::move(*parsed);
  if (!f.json_.is_object()) {
    problems.error(f.path_, 1, "", "expected a JSON object, found " + json_type_name(f.json_));
    return f;
  }
  f.ok_ = true;
  return f;
}

long JsonFile::line_of(const std::string& key) const {
  auto pos = text_.find("\"" + key + "\"");
  if (pos == std::string::npos) return 0;
  long line = 1;
  for (std::size_t i = 0; i < pos; ++i) line += text_[i] == '\n';
  return line;
}

bool JsonFile::present(const std::string& key, bool required, const char* expected) {
  if (json_.contains(key)) return true;
  if (required) problems_->error(path_, 0, key, std::string("expected ") + expected + ", found no such key");
  return false;
}

std::string JsonFile::string_field(const std::string& key, bool required, const std::string& fallback) {
  if (!present(key, required, "a string")) return fallback;
  const auto& v = json_[key];
  if (!v.is_string()) {
    problems_->error(path_, line_of(key), key, "expected a string, found " + v.dump());
    return fallback;
  }
  return v.get<std::string>();
}

// The messages name the bound that was broken: "an integer >= 1" or "an integer <= 16384".
double JsonFile::number_field(const std::string& key, bool required, double min, bool min_inclusive, double fallback,
                              double max) {
  const std::string expected = std::string("a number ") + (min_inclusive ? ">= " : "> ") + shortest(min);
  if (!present(key, required, expected.c_str())) return fallback;
  const auto& v = json_[key];
  if (!v.is_number() || !std::isfinite(v.get<double>()) ||
      (min_inclusive ? v.get<double>() < min : v.get<double>() <= min)) {
    problems_->error(path_, line_of(key), key, "expected " + expected + ", found " + v.dump());
    return fallback;
  }
  if (v.get<double>() > max) {
    problems_->error(path_, line_of(key), key, "expected a number <= " + shortest(max) + ", found " + v.dump());
    return fallback;
  }
  return v.get<double>();
}

long long JsonFile::integer_field(const std::string& key, bool required, long long min, long long max,
                                  long long fallback) {
  const std::string expected = "an integer >= " + std::to_string(min);
  if (!present(key, required, expected.c_str())) return fallback;
  const auto& v = json_[key];
  // nlohmann holds integers as int64 or uint64: compare in the type it holds, never after a cast.
  const bool above = v.is_number_unsigned() ? max < 0 || v.get<std::uint64_t>() > static_cast<std::uint64_t>(max)
                                            : v.is_number_integer() && v.get<std::int64_t>() > max;
  if (above) {
    problems_->error(path_, line_of(key), key, "expected an integer <= " + std::to_string(max) + ", found " + v.dump());
    return fallback;
  }
  if (!v.is_number_integer() || v.get<std::int64_t>() < min) {
    problems_->error(path_, line_of(key), key, "expected " + expected + ", found " + v.dump());
    return fallback;
  }
  return v.get<long long>();
}

}  // namespace gd
