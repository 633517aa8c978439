// labels.journal: the edits since the last save, one JSON line each, after a header line naming the
// generation of labels.json they extend. Each entry is one write(2) of a whole line, so a kill
// leaves whole lines plus at most one torn tail, which reading ignores and appending cuts off.
#pragma once
#include <filesystem>
#include <vector>

#include "core/labels/segments.hpp"
#include "core/util/problem.hpp"

namespace gd {

struct JournalEntry {
  long seq = 0;   // 1, 2, 3, ... within a generation
  long line = 0;  // in the file
  LabelEdit edit;
};

struct JournalContents {
  bool exists = false;
  long generation = -1;
  std::vector<JournalEntry> entries;
  std::size_t good_bytes = 0;  // the file length up to the end of the last whole, valid line
  bool torn_tail = false;      // bytes after good_bytes (an interrupted write)
  bool corrupt = false;        // whole lines that could not be read (bad_lines); the entries around them are kept
  std::vector<long> bad_lines;
};

// Reads what the journal holds; problems (a bad header, a corrupt line) become warnings. A corrupt
// line does not end the reading: the entries after it are returned too (docs/drive-format.md says
// which of them are replayed).
JournalContents read_journal(const std::filesystem::path& path, Problems& problems);

class JournalWriter {
 public:
  JournalWriter() = default;
  JournalWriter(JournalWriter&& o) noexcept;
  JournalWriter& operator=(JournalWriter&& o) noexcept;
  ~JournalWriter();

  // Replaces the journal with an empty one for `generation` (temporary file, fsync, rename).
  static JournalWriter create(const std::filesystem::path& path, long generation, bool sync);
  // Continues an existing journal after cutting off a torn tail.
  static JournalWriter resume(const std::filesystem::path& path, const JournalContents& contents, bool sync);

  bool is_open() const { return fd_ >= 0; }
  long generation() const { return generation_; }
  // Appends one entry and makes it durable before returning (throws IoError).
  void append(long seq, const LabelEdit& edit);

 private:
  int fd_ = -1;
  long generation_ = -1;
  bool sync_ = true;
  std::filesystem::path path_;
};

}  // namespace gd
