// Shared pieces of the text-format importers: finding columns by name, numbers with a decimal comma,
// frame sizes ("960x720"), and guessing which format a file really is, for the messages of a file
// given with the wrong --format or the wrong separator.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/util/csv.hpp"

namespace gd {

struct FrameSize {
  int width = 0, height = 0;
};
// "960x720" (also "960X720", "960 x 720"); nullopt when malformed or not positive.
std::optional<FrameSize> parse_frame_size(std::string_view s);
std::string to_string(const FrameSize& s);

// The column whose name equals one of `names` (case-insensitive, surrounding spaces ignored); -1 if none.
int find_column(const std::vector<std::string_view>& header, std::initializer_list<std::string_view> names);

// A column name split into its base and its unit: "Gaze point X [DACS px]" -> ("gaze point x", "dacs px"),
// "GazePointX (ADCSpx)" -> ("gazepointx", "adcspx"). Both lower case.
struct ColumnName {
  std::string base, unit;
};
ColumnName split_column_name(std::string_view name);

// A number that may use a decimal comma ("0,5123"); sets *comma when the comma was needed.
std::optional<double> parse_number(std::string_view s, bool* comma = nullptr);

// The header as the user would recognise it: fields joined by the separator, shortened.
std::string describe_header(const std::vector<std::string_view>& fields, char separator);

// A guess at what a file is from its first bytes, as a hint for messages: "a Tobii Pro SDK CSV
// (--format tobii)"; empty when nothing matches. `exclude` is the format the caller expected.
std::string guess_format(std::string_view head, std::string_view exclude);

// When a header row did not split into the columns expected, says which other separator it uses:
// "';'" or "tab"; empty when no other separator explains it.
std::string other_separator(std::string_view line, char expected);

// The first `bytes` bytes of a file (empty when unreadable), for guess_format.
std::string file_head(const std::string& path, std::size_t bytes = 4096);

// Throws the InputError for a header that lacks the columns a format needs ("missing: a, b"), with
// hints: another separator that would split it, and the format the file looks like instead.
[[noreturn]] void refuse_header(const std::string& path, long line, const std::string& expected,
                                const std::vector<std::string_view>& header, char separator, const std::string& missing,
                                std::string_view format);

// Refuses a file whose first bytes (`head`) are an image or hold NUL bytes: not a text table at all.
void refuse_binary(const std::string& path, const std::string& head, const std::string& expected);

class TableReader;

// Refuses a binary file, and an empty one (no non-blank row) with `expected`; else leaves the
// reader on its first row.
void start_table(TableReader& in, const std::string& expected);

// A header row kept beyond the reader's next row: the names, and views into them for find_column.
struct Header {
  long line = 0;
  std::vector<std::string> names;
  std::vector<std::string_view> views;
  explicit Header(const CsvRow& row);
  Header(const Header&) = delete;
  Header& operator=(const Header&) = delete;
};

}  // namespace gd
