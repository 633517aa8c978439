// The one way gazedrop parses JSON that came from a file or another process: nesting deeper than
// json_max_depth and a key repeated in one object are refused, and every parse error (syntax, a
// number out of range, bad UTF-8) is reported as `file:line: field: expected ..., found ...`
// (docs/drive-format.md, "Rules for every JSON file").
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "core/util/problem.hpp"

namespace gd {

// Deeper than any file gazedrop writes (a model header nests 4 levels), far below what would
// exhaust the stack of a recursive copy, comparison or dump of the value.
inline constexpr int json_max_depth = 32;

// Parses `text` from `display_path`; `first_line` is the line of the text's first byte in that file
// (a journal line, a header inside a binary file: 0 means "no line"). Throws InputError.
nlohmann::json parse_json(std::string_view text, const std::string& display_path, long first_line = 1);

// The same, recording the problem in `problems` and returning nothing instead of throwing.
std::optional<nlohmann::json> parse_json(std::string_view text, const std::string& display_path, Problems& problems,
                                         long first_line = 1);

}  // namespace gd
