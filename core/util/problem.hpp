// Problems found in user input, reported as `file:line: field: expected ..., found ...`.
// Library code collects these instead of printing; the app decides how to show them.
#pragma once
#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace gd {

enum class Severity { warning, error };

struct Problem {
  Severity severity = Severity::error;
  std::string file;     // path as the user gave it; empty when not about a file
  long line = 0;        // 1-based; 0 when about the whole file
  std::string field;    // column or key; empty when not about one field
  std::string message;  // "expected ..., found ..." or a plain sentence

  std::string str() const;
};

// An ordered list of problems. Repeats of the same (file, field, kind of message) beyond a cap are
// counted, not stored, so a file with a million bad rows still gives a readable report.
class Problems {
 public:
  explicit Problems(std::size_t cap_per_kind = 10) : cap_(cap_per_kind) {}

  void add(Problem p);
  void error(std::string file, long line, std::string field, std::string message);
  void warning(std::string file, long line, std::string field, std::string message);
  void append(const Problems& other);

  bool has_errors() const { return errors_ > 0; }
  std::size_t error_count() const { return errors_; }
  std::size_t warning_count() const { return warnings_; }
  bool empty() const { return items_.empty(); }
  const std::vector<Problem>& items() const { return items_; }
  // The stored problems followed by one "... and N more" line per capped kind.
  std::vector<std::string> lines() const;
  std::string str() const;  // lines() joined with '\n'

 private:
  std::size_t cap_;
  std::vector<Problem> items_;
  std::map<std::string, std::size_t> seen_per_kind_;  // key: severity|file|field|message-head
  std::map<std::string, std::pair<Problem, std::size_t>> suppressed_;
  std::size_t errors_ = 0, warnings_ = 0;
};

// Thrown by library code when input is refused; carries every problem found, not only the first.
class InputError : public std::runtime_error {
 public:
  explicit InputError(Problems problems);
  InputError(std::string file, long line, std::string field, std::string message);
  const Problems& problems() const { return problems_; }

 private:
  Problems problems_;
};

// `s` with every byte that is not part of a valid UTF-8 sequence written as `\xNN` (and, with
// `controls`, control characters too), so that messages quoting file bytes stay valid UTF-8 text
// and a JSON dump of them never throws.
std::string escape_bytes(std::string_view s, bool controls = true);

}  // namespace gd
