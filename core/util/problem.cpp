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

// The length of the valid UTF-8 sequence at s[i] (1..4), or 0 when the byte starts none.
static std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  std::size_t n = c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((b(i + k) & 0xC0) != 0x80) return 0;
  // Overlong forms, surrogates and code points above U+10FFFF.
  if ((c == 0xE0 && b(i + 1) < 0xA0) || (c == 0xED && b(i + 1) > 0x9F) || (c == 0xF0 && b(i + 1) < 0x90) ||
      (c == 0xF4 && b(i + 1) > 0x8F))
    return 0;
  return n;
}

std::string escape_bytes(std::string_view s, bool controls) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const std::size_t n = utf8_length(s, i);
    if (n == 0 || (controls && (c < 0x20 || c == 0x7F))) {
      out += "\\x";
      out += digits[c >> 4];
      out += digits[c & 15];
      ++i;
    } else {
      out.append(s.substr(i, n));
      i += n;
    }
  }
  return out;
}

void Problems::add(Problem p) {
  // Messages quote bytes from files: keep them valid UTF-8 whatever the file held.
  p.field = escape_bytes(p.field, false);
  p.message = escape_bytes(p.message, false);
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
