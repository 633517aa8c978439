#include "core/import/text_table.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>

#include "core/import/table_reader.hpp"
#include "core/util/problem.hpp"

namespace gd {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

}  // namespace

std::optional<FrameSize> parse_frame_size(std::string_view s) {
  s = trim(s);
  auto x = s.find_first_of("xX");
  if (x == std::string_view::npos) return std::nullopt;
  auto w = parse_int(s.substr(0, x)), h = parse_int(s.substr(x + 1));
  if (!w || !h || *w < 1 || *h < 1 || *w > 1'000'000 || *h > 1'000'000) return std::nullopt;
  return FrameSize{static_cast<int>(*w), static_cast<int>(*h)};
}

std::string to_string(const FrameSize& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

int find_column(const std::vector<std::string_view>& header, std::initializer_list<std::string_view> names) {
  for (std::string_view name : names)
    for (std::size_t i = 0; i < header.size(); ++i)
      if (iequals(trim(header[i]), name)) return static_cast<int>(i);
  return -1;
}

ColumnName split_column_name(std::string_view name) {
  name = trim(name);
  ColumnName c;
  if (!name.empty() && (name.back() == ']' || name.back() == ')')) {
    char open = name.back() == ']' ? '[' : '(';
    auto pos = name.rfind(open);
    if (pos != std::string_view::npos) {
      c.unit = lower(trim(name.substr(pos + 1, name.size() - pos - 2)));
      name = trim(name.substr(0, pos));
    }
  }
  c.base = lower(name);
  return c;
}

std::optional<double> parse_number(std::string_view s, bool* comma) {
  if (auto v = parse_double(s)) return v;
  s = trim(s);
  auto pos = s.find(',');
  if (pos == std::string_view::npos || s.find(',', pos + 1) != std::string_view::npos ||
      s.find('.') != std::string_view::npos)
    return std::nullopt;
  std::string dotted(s);
  dotted[pos] = '.';
  auto v = parse_double(dotted);
  if (v && comma) *comma = true;
  return v;
}

std::string describe_header(const std::vector<std::string_view>& fields, char separator) {
  std::string s;
  for (auto f : fields) {
    if (!s.empty()) s += separator == '\t' ? std::string("<tab>") : std::string(1, separator);
    s += std::string(f);
    if (s.size() > 120) return describe_field(s.substr(0, 120));
  }
  return describe_field(s);
}

std::string guess_format(std::string_view head, std::string_view exclude) {
  if (head.size() >= 4 && static_cast<unsigned char>(head[0]) == 0x89 && head.substr(1, 3) == "PNG")
    return "a PNG image, not a text file";
  if (head.size() >= 3 && static_cast<unsigned char>(head[0]) == 0xFF && static_cast<unsigned char>(head[1]) == 0xD8)
    return "a JPEG image, not a text file";
  if (head.size() >= 2 &&
      ((static_cast<unsigned char>(head[0]) == 0xFF && static_cast<unsigned char>(head[1]) == 0xFE) ||
       (static_cast<unsigned char>(head[0]) == 0xFE && static_cast<unsigned char>(head[1]) == 0xFF)))
    return "UTF-16 text, not a text file in UTF-8 (export or save it as UTF-8)";
  const std::string h = lower(head);
  struct Sign {
    const char* format;
    const char* text;
    std::vector<const char*> marks;
  };
  static const std::vector<Sign> signs = {
      {"tobii", "a Tobii Pro SDK CSV (--format tobii)", {"device_time_stamp", "gaze_point_on_display_area"}},
      {"pupil", "a Pupil Player gaze_positions.csv (--format pupil)", {"norm_pos_x"}},
      {"dreyeve", "a DR(eye)VE etg_samples.txt (--format dreyeve)", {"frame_etg"}},
      {"datad", "a DATAD feature CSV (--format datad)", {"screenpoint2d_x"}},
      {"tobii-tsv",
       "a Tobii Studio / Pro Lab TSV export (--format tobii-tsv)",
       {"recordingtimestamp", "recording timestamp", "gazepointx", "gaze point x", "mappedfixationpointx"}},
      {"udacity",
       "a Udacity driving_log.csv (gazedrop import udacity)",
       {"center,left,right", "img/center_", "img\\center_"}},
      {"drive", "a gazedrop drive.json", {"gazedrop-drive/1"}},
      {"gaze.csv", "a gazedrop gaze.csv (already imported)", {"t,x,y,valid"}},
  };
  for (const auto& sign : signs) {
    if (sign.format == exclude) continue;
    for (const char* mark : sign.marks)
      if (h.find(mark) != std::string::npos) return sign.text;
  }
  return "";
}

std::string other_separator(std::string_view line, char expected) {
  struct Candidate {
    char c;
    const char* name;
  };
  static const Candidate candidates[] = {{';', "';'"}, {'\t', "tab"}, {',', "','"}, {' ', "space"}};
  const long have = std::count(line.begin(), line.end(), expected);
  for (const auto& c : candidates) {
    if (c.c == expected) continue;
    if (std::count(line.begin(), line.end(), c.c) >= std::max(2L, have + 2)) return c.name;
  }
  return "";
}

std::string file_head(const std::string& path, std::size_t bytes) {
  std::ifstream f(path, std::ios::binary);
  std::string s(bytes, '\0');
  f.read(s.data(), static_cast<std::streamsize>(bytes));
  s.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, f.gcount())));
  return s;
}

void refuse_header(const std::string& path, long line, const std::string& expected,
                   const std::vector<std::string_view>& header, char separator, const std::string& missing,
                   std::string_view format) {
  const std::string head = file_head(path);
  refuse_binary(path, head, expected);
  const std::string guess = guess_format(head, format);
  std::string msg = "expected " + expected;
  if (!missing.empty()) msg += " (missing: " + missing + ")";
  msg += ", found " + describe_header(header, separator);
  if (header.size() <= 2) {
    std::string first = head.substr(0, head.find('\n'));
    std::string sep = other_separator(first, separator);
    if (!sep.empty())
      msg += "; the fields seem separated by " + sep + ", not " +
             (separator == '\t'  ? std::string("tab")
              : separator == ' ' ? std::string("space")
                                 : "'" + std::string(1, separator) + "'");
  }
  if (!guess.empty()) msg += "; this looks like " + guess;
  throw InputError(path, line, "header", msg);
}

void refuse_binary(const std::string& path, const std::string& head, const std::string& expected) {
  const std::string guess = guess_format(head, "");
  if (guess.find("not a text file") != std::string::npos || head.find('\0') != std::string::npos)
    throw InputError(path, 0, "", "expected " + expected + ", found " + (guess.empty() ? "a binary file" : guess));
}

void start_table(TableReader& in, const std::string& expected) {
  refuse_binary(in.path(), in.head(), expected);
  if (!in.next()) throw InputError(in.path(), 0, "", "expected " + expected + ", found an empty file");
}

Header::Header(const CsvRow& row) : line(row.line) {
  names.reserve(row.fields.size());
  for (auto f : row.fields) names.emplace_back(f);
  for (const auto& n : names) views.emplace_back(n);
}

}  // namespace gd
