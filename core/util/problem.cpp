#include "core/util/problem.hpp"

namespace gd {

std::string Problem::str() const {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  if (!s.empty()) s += ": ";
  if (!field.empty()) s += field + ": ";
  if (severity == Severity::warning) s += "warning: ";
  return s + message;
}

static std::string kind_key(const Problem& p) {
  // Messages of one kind share their head ("expected a number, found 'x'" -> "expected a number").
  std::string head = p.message.substr(0, p.message.find(", found"));
  return std::to_string(static_cast<int>(p.severity)) + "|" + p.file + "|" + p.field + "|" + head;
}

void Problems::add(Problem p) {
  (p.severity == Severity::error ? errors_ : warnings_)++;
  std::string key = kind_key(p);
  if (++seen_per_kind_[key] > cap_) {
    auto& s = suppressed_[key];
    if (s.second == 0) s.first = p;
    ++s.second;
    return;
  }
  items_.push_back(std::move(p));
}

void Problems::error(std::string file, long line, std::string field, std::string message) {
  add({Severity::error, std::move(file), line, std::move(field), std::move(message)});
}

void Problems::warning(std::string file, long line, std::string field, std::string message) {
  add({Severity::warning, std::move(file), line, std::move(field), std::move(message)});
}

void Problems::append(const Problems& other) {
  for (const auto& p : other.items_) add(p);
  for (const auto& [key, s] : other.suppressed_)
    for (std::size_t i = 0; i < s.second; ++i) add(s.first);
}

std::vector<std::string> Problems::lines() const {
  std::vector<std::string> out;
  for (const auto& p : items_) out.push_back(p.str());
  for (const auto& [key, s] : suppressed_) {
    std::string where = s.first.file;
    if (!s.first.field.empty()) where += ": " + s.first.field;
    out.push_back(where + ": ... and " + std::to_string(s.second) + " more " +
                  (s.first.severity == Severity::error ? "errors" : "warnings") + " like the above");
  }
  return out;
}

std::string Problems::str() const {
  std::string s;
  for (const auto& l : lines()) s += (s.empty() ? "" : "\n") + l;
  return s;
}

InputError::InputError(Problems problems) : std::runtime_error(problems.str()), problems_(std::move(problems)) {}

static Problems single(std::string file, long line, std::string field, std::string message) {
  Problems p;
  p.error(std::move(file), line, std::move(field), std::move(message));
  return p;
}

InputError::InputError(std::string file, long line, std::string field, std::string message)
    : InputError(single(std::move(file), line, std::move(field), std::move(message))) {}

}  // namespace gd
