#include "core/import/table_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/util/problem.hpp"

namespace gd {

TableReader::TableReader(std::string path, TableOptions options) : path_(std::move(path)), options_(options) {
  // O_NONBLOCK until fstat shows a regular file: a FIFO would block the open, a device never end.
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd_ < 0)
    throw InputError(
        path_, 0, "",
        errno == ENOENT ? std::string("file not found") : std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    const bool dir = S_ISDIR(st.st_mode);
    ::close(fd_);
    fd_ = -1;
    throw InputError(
        path_, 0, "",
        dir ? "expected a file, found a folder" : "expected a regular file, found a FIFO, device or socket");
  }
  file_size_ = static_cast<std::size_t>(st.st_size);
  if (int flags = ::fcntl(fd_, F_GETFL); flags >= 0) ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK);
  // 1 MiB chunks, or less for a small file: fresh pages cost ~11 us each here, so a 1 KB file must
  // not touch 256 of them.
  buf_.resize(std::clamp<std::size_t>(file_size_ + 1, 4096, std::size_t{1} << 20));
  fill();
  head_.assign(buf_.data() + begin_, std::min<std::size_t>(end_ - begin_, 4096));
  has_ahead_ = read_line(ahead_, ahead_line_);
}

TableReader::~TableReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool TableReader::fill() {
  if (eof_) return false;
  if (begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == buf_.size()) buf_.resize(buf_.size() * 2);  // a line longer than the buffer
  while (true) {
    ssize_t r = ::read(fd_, buf_.data() + end_, buf_.size() - end_);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw InputError(path_, 0, "", std::string("cannot read: ") + std::strerror(errno));
    if (r == 0) {
      eof_ = true;
      return false;
    }
    end_ += static_cast<std::size_t>(r);
    return true;
  }
}

bool TableReader::read_line(std::string& into, long& line_number) {
  while (true) {
    const char* start = buf_.data() + begin_;
    const void* nl = std::memchr(start, '\n', end_ - begin_);
    if (!nl && !eof_) {
      fill();
      continue;
    }
    if (!nl && begin_ == end_) return false;
    const std::size_t len = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - start) : end_ - begin_;
    std::string_view text(start, len);
    begin_ += len + (nl ? 1 : 0);
    consumed_ += len + (nl ? 1 : 0);
    ++line_;
    while (!text.empty() && text.back() == '\r') text.remove_suffix(1);  // "\r\n" and "\r\r\n"
    if (first_line_) {
      first_line_ = false;
      if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
          static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF)
        text.remove_prefix(3);
    }
    if (trim(text).empty()) continue;
    into.assign(text.data(), text.size());
    line_number = line_;
    return true;
  }
}

bool TableReader::next() {
  if (!has_ahead_) return false;
  std::swap(current_, ahead_);
  row_.line = ahead_line_;
  has_ahead_ = read_line(ahead_, ahead_line_);
  split(current_);
  ++rows_;
  return true;
}

// The rules of CsvFile::parse (or runs of blanks as one separator) on one line held in `line`; quoted
// fields are unescaped in place.
void TableReader::split(std::string& line) {
  row_.fields.clear();
  char* base = line.data();
  const std::size_t len = line.size();
  if (options_.whitespace) {
    std::size_t i = 0;
    while (true) {
      while (i < len && (base[i] == ' ' || base[i] == '\t')) ++i;
      if (i >= len) return;
      std::size_t start = i;
      while (i < len && base[i] != ' ' && base[i] != '\t') ++i;
      row_.fields.emplace_back(base + start, i - start);
    }
  }
  CsvOptions csv;
  csv.delimiter = options_.delimiter;
  split_csv_line(base, len, csv, row_.fields);
}

std::size_t TableReader::estimated_rows() const {
  if (consumed_ == 0 || line_ == 0) return 1024;
  const double per_line = static_cast<double>(consumed_) / static_cast<double>(line_);
  return static_cast<std::size_t>(static_cast<double>(file_size_) / per_line * 1.05) + 16;
}

}  // namespace gd
