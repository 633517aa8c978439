#include "core/util/csv.hpp"

#include <charconv>

#include "core/util/fs.hpp"
#include "core/util/problem.hpp"

namespace gd {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

void split_csv_line(char* base, std::size_t len, const CsvOptions& options, std::vector<std::string_view>& fields) {
  const bool space_delim = options.delimiter == ' ' || options.delimiter == '\t';
  std::size_t i = 0;
  while (true) {
    if (options.collapse_delimiters)
      while (i < len && base[i] == options.delimiter) ++i;
    std::size_t start = i;
    std::string_view field;
    std::size_t q = start;
    while (q < len && (base[q] == ' ' || base[q] == '\t') && !space_delim) ++q;
    if (q < len && base[q] == '"') {
      // Quoted field: unescape "" in place; content ends at the closing quote.
      std::size_t r = q + 1, w = q + 1;
      while (r < len) {
        if (base[r] == '"') {
          if (r + 1 < len && base[r + 1] == '"') {
            base[w++] = '"';
            r += 2;
            continue;
          }
          break;
        }
        base[w++] = base[r++];
      }
      field = std::string_view(base + q + 1, w - (q + 1));
      i = r < len ? r + 1 : len;
      while (i < len && base[i] != options.delimiter) ++i;
    } else {
      while (i < len && base[i] != options.delimiter) ++i;
      field = std::string_view(base + start, i - start);
      if (!space_delim) field = trim(field);
    }
    fields.push_back(field);
    if (i >= len) break;
    ++i;  // skip the delimiter
    if (options.collapse_delimiters) {
      while (i < len && base[i] == options.delimiter) ++i;
      if (i >= len) break;
    }
  }
}

CsvFile CsvFile::read(const std::filesystem::path& path, CsvOptions options) {
  return parse(read_file(path), path.string(), options);
}

CsvFile CsvFile::parse(std::string content, std::string display_path, CsvOptions options) {
  CsvFile f;
  f.path_ = std::move(display_path);
  f.content_ = std::make_unique<std::string>(std::move(content));
  char* data = f.content_->data();
  std::size_t n = f.content_->size();
  std::size_t pos = 0;
  if (n >= 3 && static_cast<unsigned char>(data[0]) == 0xEF && static_cast<unsigned char>(data[1]) == 0xBB &&
      static_cast<unsigned char>(data[2]) == 0xBF)
    pos = 3;
  long line = 0;
  while (pos < n) {
    ++line;
    std::size_t end = f.content_->find('\n', pos);
    bool terminated = end != std::string::npos;
    if (!terminated) end = n;
    std::size_t stop = end;
    while (stop > pos && data[stop - 1] == '\r') --stop;  // "\r\n" and "\r\r\n"
    std::string_view text(data + pos, stop - pos);
    if (!terminated) f.last_line_unterminated_ = !text.empty();
    pos = terminated ? end + 1 : n;
    if (options.skip_blank_lines && trim(text).empty()) continue;

    CsvRow row;
    row.line = line;
    split_csv_line(data + (text.data() - data), text.size(), options, row.fields);
    f.rows_.push_back(std::move(row));
  }
  return f;
}

std::optional<double> parse_double(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<long long> parse_int(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  long long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

std::string describe_field(std::string_view s) {
  if (s.empty()) return "empty";
  // Non-UTF-8 and control bytes as \xNN: the message stays printable and valid UTF-8 (info --json).
  std::string out = "'" + escape_bytes(s.substr(0, 40));
  if (s.size() > 40) out += "...";
  return out + "'";
}

}  // namespace gd
