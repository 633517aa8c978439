// Streams a delimited text file row by row through reused buffers, for tracker exports of hundreds of
// MB: the rows CsvFile would give (1-based line numbers, "\n", "\r\n" and "\r\r\n" ends, a UTF-8 BOM,
// blank lines skipped, fields trimmed unless the delimiter is a space or tab, double-quoted fields),
// in constant memory and without touching fresh pages per row (fresh memory is expensive here: a
// whole-file read of a 300 MB export took 4 s, streaming it 0.3 s).
#pragma once
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "core/util/csv.hpp"

namespace gd {

struct TableOptions {
  char delimiter = ',';
  bool whitespace = false;  // any run of spaces and tabs delimits (DR(eye)VE); `delimiter` is ignored
};

class TableReader {
 public:
  // Opens the file (InputError naming it when missing or unreadable) and reads its first bytes.
  TableReader(std::string path, TableOptions options = {});
  ~TableReader();
  TableReader(const TableReader&) = delete;
  TableReader& operator=(const TableReader&) = delete;

  // Advances to the next non-blank row; false at the end. The row's fields stay valid until the
  // next call.
  bool next();
  const CsvRow& row() const { return row_; }
  // Whether the current row is the file's last non-blank one (a cut-short last row is skipped, not fatal).
  bool last() const { return !has_ahead_; }

  const std::string& path() const { return path_; }
  const std::string& head() const { return head_; }  // the first 4 KiB, for guess_format and refuse_binary
  // The number of rows the file probably holds, from the bytes read so far (for reserve()).
  std::size_t estimated_rows() const;

 private:
  bool read_line(std::string& into, long& line_number);  // the next non-blank raw line, ends stripped
  bool fill();                                           // reads more bytes; false at the end of the file
  void split(std::string& line);

  std::string path_, head_;
  TableOptions options_;
  int fd_ = -1;
  std::vector<char> buf_;
  std::size_t begin_ = 0, end_ = 0;  // unread bytes are buf_[begin_, end_)
  bool eof_ = false, first_line_ = true;
  long line_ = 0;  // lines consumed so far
  std::size_t file_size_ = 0, consumed_ = 0;
  std::size_t rows_ = 0;
  std::string current_, ahead_;  // the current row's text and the one after it
  long ahead_line_ = 0;
  bool has_ahead_ = false;
  CsvRow row_;
};

}  // namespace gd
