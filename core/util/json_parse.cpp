#include "core/util/json_parse.hpp"

#include <algorithm>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

namespace gd {

namespace {

using nlohmann::json;

// A char iterator that records the furthest byte the parser has read, so that errors raised
// without a position (a refused key, a number out of range) still get their line.
struct Cursor {
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  const char* p = nullptr;
  const char** mark = nullptr;

  reference operator*() const {
    *mark = p;
    return *p;
  }
  Cursor& operator++() {
    ++p;
    return *this;
  }
  Cursor operator++(int) {
    Cursor c = *this;
    ++p;
    return c;
  }
  bool operator==(const Cursor& o) const { return p == o.p; }
  bool operator!=(const Cursor& o) const { return p != o.p; }
};

// Thrown from the parser callback; carries the problem without its line (added by the caller).
struct Refused {
  std::string field, message;
};

struct Level {
  bool object = false;
  std::map<std::string, long> keys;  // key -> line, for "first at line N"
  std::string key;                   // the current key, for the field name of a problem
};

// "gaze.device"; a deep path is cut after four keys ("notes.n.n.n...").
std::string field_of(const std::vector<Level>& levels) {
  std::string f;
  int keys = 0;
  for (const auto& l : levels) {
    if (!l.object || l.key.empty()) continue;
    if (++keys > 4) return f + "...";
    f += (f.empty() ? "" : ".") + l.key;
  }
  return f;
}

// nlohmann's message without its "[json.exception...] parse error at line 1, column 2: " prefix.
// (shortened: its "last read" part quotes the text, which may be long).
std::string plain_message(const std::string& what) {
  std::string m = what;
  for (const char* head : {"syntax error", "number overflow", "invalid string", "invalid literal"})
    if (auto pos = what.find(head); pos != std::string::npos) {
      m = what.substr(pos);
      break;
    }
  if (m.size() > 200) m = m.substr(0, 200) + "...";
  return m;
}

}  // namespace

nlohmann::json parse_json(std::string_view text, const std::string& display_path, long first_line) {
  const char* begin = text.data();
  const char* mark = begin;
  // The line of a byte, counted on from the last byte asked for: every key asks for its line (for
  // "first at line N"), and counting from the start each time made a text of many keys quadratic
  // (a 64 KB model header took over 100 ms; docs/testing.md, "Fuzzing runs").
  std::size_t counted = 0;  // newlines before text[counted] are in line_count
  long line_count = first_line;
  auto line_at = [&](std::size_t offset) -> long {
    if (first_line <= 0) return 0;
    offset = std::min(offset, text.size());
    if (offset < counted) counted = 0, line_count = first_line;  // an earlier byte: count again
    line_count += static_cast<long>(std::count(text.begin() + static_cast<std::ptrdiff_t>(counted),
                                               text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
    counted = offset;
    return line_count;
  };
  auto here = [&] { return line_at(static_cast<std::size_t>(mark - begin)); };

  std::vector<Level> levels;
  auto callback = [&](int, json::parse_event_t event, json& parsed) -> bool {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (levels.size() >= static_cast<std::size_t>(json_max_depth))
          throw Refused{field_of(levels), "expected JSON nested at most " + std::to_string(json_max_depth) +
                                              " levels deep, found deeper nesting"};
        levels.push_back({event == json::parse_event_t::object_start, {}, {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!levels.empty()) levels.pop_back();
        break;
      case json::parse_event_t::key: {
        if (levels.empty()) break;
        Level& l = levels.back();
        l.key = parsed.get<std::string>();
        const long line = here();
        auto [it, fresh] = l.keys.emplace(l.key, line);
        if (!fresh)
          throw Refused{field_of(levels),
                        "expected each key once in an object, found '" + l.key + "' again" +
                            (it->second > 0 ? " (first at line " + std::to_string(it->second) + ")" : "")};
        break;
      }
      case json::parse_event_t::value:
        break;
    }
    return true;
  };

  try {
    return json::parse(Cursor{begin, &mark}, Cursor{begin + text.size(), &mark}, callback);
  } catch (const Refused& r) {
    throw InputError(display_path, here(), r.field, r.message);
  } catch (const json::parse_error& e) {
    const std::size_t byte = e.byte > 0 ? e.byte - 1 : 0;
    throw InputError(display_path, line_at(byte), "", "expected valid JSON, found a " + plain_message(e.what()));
  } catch (const json::out_of_range& e) {
    // "number overflow parsing '1e400'": a number that does not fit a double.
    const std::string what = e.what();
    const auto q = what.find('\'');
    const std::string number = q == std::string::npos ? "" : what.substr(q);
    throw InputError(
        display_path, here(), field_of(levels),
        "expected a number within the range of a double, found " + (number.empty() ? plain_message(what) : number));
  } catch (const json::exception& e) {
    throw InputError(display_path, here(), field_of(levels), "expected valid JSON, found " + plain_message(e.what()));
  }
}

std::optional<nlohmann::json> parse_json(std::string_view text, const std::string& display_path, Problems& problems,
                                         long first_line) {
  try {
    return parse_json(text, display_path, first_line);
  } catch (const InputError& e) {
    problems.append(e.problems());
    return std::nullopt;
  }
}

}  // namespace gd
