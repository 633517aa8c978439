// A strict, small CSV reader: whole file in memory, rows with 1-based line numbers, fields as views.
// Handles "\n", "\r\n" and "\r\r\n" line ends, a UTF-8 BOM, and optional double-quoted fields.
#pragma once
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gd {

struct CsvRow {
  long line = 0;                         // 1-based line number in the file
  std::vector<std::string_view> fields;  // trimmed of surrounding spaces and tabs (unless the delimiter is one)
};

struct CsvOptions {
  char delimiter = ',';
  bool skip_blank_lines = true;
  bool collapse_delimiters = false;  // for space-separated files: runs of the delimiter count as one
};

class CsvFile {
 public:
  // Throws InputError when the file cannot be read.
  static CsvFile read(const std::filesystem::path& path, CsvOptions options = {});
  static CsvFile parse(std::string content, std::string display_path, CsvOptions options = {});

  const std::string& path() const { return path_; }
  const std::vector<CsvRow>& rows() const { return rows_; }
  bool last_line_unterminated() const { return last_line_unterminated_; }

  CsvFile(CsvFile&&) noexcept = default;
  CsvFile& operator=(CsvFile&&) noexcept = default;

 private:
  CsvFile() = default;
  std::string path_;
  // Fields view into this string. It lives on the heap so that it never moves: moving a short
  // std::string moves its characters (small-string optimisation) and would leave the views dangling.
  std::unique_ptr<std::string> content_;
  std::vector<CsvRow> rows_;
  bool last_line_unterminated_ = false;
};

// Splits one line (without its line end) into fields by the rules above; quoted fields are unescaped in
// place, so the views point into `base`. Appends to `fields`.
void split_csv_line(char* base, std::size_t len, const CsvOptions& options, std::vector<std::string_view>& fields);

// Whole-field numeric parsing. parse_double accepts "nan"/"inf" (callers check finiteness) and a
// leading '+'; neither accepts trailing garbage.
std::optional<double> parse_double(std::string_view s);
std::optional<long long> parse_int(std::string_view s);
// For messages: the field quoted and shortened ("'abc'", "empty").
std::string describe_field(std::string_view s);
std::string_view trim(std::string_view s);

}  // namespace gd
