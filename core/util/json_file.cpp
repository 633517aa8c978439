#include "core/util/json_file.hpp"

#include <cmath>

#include "core/util/format.hpp"
#include "core/util/fs.hpp"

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
  try {
    f.json_ = nlohmann::json::parse(f.text_);
  } catch (const nlohmann::json::parse_error& e) {
    std::size_t byte = e.byte > 0 ? e.byte - 1 : 0;
    long line = 1;
    for (std::size_t i = 0; i < byte && i < f.text_.size(); ++i) line += f.text_[i] == '\n';
    std::string what = e.what();
    auto pos = what.find("syntax error");
    problems.error(f.path_, line, "", "expected valid JSON, found a " + (pos != std::string::npos ? what.substr(pos) : std::string("syntax error")));
    return f;
  }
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

double JsonFile::number_field(const std::string& key, bool required, double min, bool min_inclusive, double fallback) {
  std::string expected = std::string("a number ") + (min_inclusive ? ">= " : "> ") + shortest(min);
  if (!present(key, required, expected.c_str())) return fallback;
  const auto& v = json_[key];
  if (!v.is_number() || !std::isfinite(v.get<double>()) ||
      (min_inclusive ? v.get<double>() < min : v.get<double>() <= min)) {
    problems_->error(path_, line_of(key), key, "expected " + expected + ", found " + v.dump());
    return fallback;
  }
  return v.get<double>();
}

long long JsonFile::integer_field(const std::string& key, bool required, long long min, long long fallback) {
  std::string expected = "an integer >= " + std::to_string(min);
  if (!present(key, required, expected.c_str())) return fallback;
  const auto& v = json_[key];
  if (!v.is_number_integer() || v.get<long long>() < min) {
    problems_->error(path_, line_of(key), key, "expected " + expected + ", found " + v.dump());
    return fallback;
  }
  return v.get<long long>();
}

}  // namespace gd
