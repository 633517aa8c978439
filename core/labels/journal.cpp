#include "core/labels/journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include "core/util/csv.hpp"
#include "core/util/fs.hpp"

namespace gd {

namespace fs = std::filesystem;

JournalContents read_journal(const fs::path& path, Problems& problems) {
  JournalContents c;
  std::error_code ec;
  if (!fs::exists(path, ec)) return c;
  c.exists = true;
  std::string text = read_file(path);
  std::size_t pos = 0;
  long line = 0;
  long expected_seq = 1;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    ++line;
    if (nl == std::string::npos) {  // no newline: the write was interrupted
      c.torn_tail = true;
      break;
    }
    std::string_view l(text.data() + pos, nl - pos);
    nlohmann::json j = nlohmann::json::parse(l, nullptr, false);
    bool ok = !j.is_discarded() && j.is_object();
    if (ok && line == 1) {
      ok = j.value("format", "") == "gazedrop-journal/1" && j.contains("generation") && j["generation"].is_number_integer();
      if (ok) c.generation = j["generation"].get<long>();
      else problems.warning(path.string(), line, "header", "expected {\"format\": \"gazedrop-journal/1\", \"generation\": G}, found " + std::string(l.substr(0, 60)));
    } else if (ok) {
      try {
        if (!j.contains("seq") || !j["seq"].is_number_integer()) throw std::invalid_argument("expected an integer 'seq'");
        long seq = j["seq"].get<long>();
        LabelEdit e = LabelEdit::from_json(j);
        if (seq < expected_seq) {
          problems.warning(path.string(), line, "seq", "expected " + std::to_string(expected_seq) + ", found " + std::to_string(seq) + " (a repeated entry, skipped)");
        } else {
          if (seq != expected_seq)
            problems.warning(path.string(), line, "seq", "expected " + std::to_string(expected_seq) + ", found " + std::to_string(seq));
          c.entries.push_back({seq, std::move(e)});
          expected_seq = seq + 1;
        }
      } catch (const std::invalid_argument& e) {
        problems.warning(path.string(), line, "", e.what());
        ok = false;
      }
    } else {
      problems.warning(path.string(), line, "", "expected a JSON object, found " + describe_field(l));
    }
    if (!ok) {
      if (line == 1) c.generation = -1;
      c.corrupt = true;
      break;
    }
    pos = nl + 1;
    c.good_bytes = pos;
  }
  if (c.corrupt || c.torn_tail) c.torn_tail = c.good_bytes < text.size();
  return c;
}

JournalWriter::JournalWriter(JournalWriter&& o) noexcept { *this = std::move(o); }

JournalWriter& JournalWriter::operator=(JournalWriter&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    generation_ = o.generation_;
    sync_ = o.sync_;
    path_ = std::move(o.path_);
    o.fd_ = -1;
  }
  return *this;
}

JournalWriter::~JournalWriter() {
  if (fd_ >= 0) ::close(fd_);
}

static int open_append(const fs::path& path) {
  int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) throw IoError(errno_message("cannot open the journal", path));
  return fd;
}

JournalWriter JournalWriter::create(const fs::path& path, long generation, bool sync) {
  nlohmann::json header = {{"format", "gazedrop-journal/1"}, {"generation", generation}};
  atomic_write_file(path, header.dump() + "\n");
  JournalWriter w;
  w.fd_ = open_append(path);
  w.generation_ = generation;
  w.sync_ = sync;
  w.path_ = path;
  return w;
}

JournalWriter JournalWriter::resume(const fs::path& path, const JournalContents& c, bool sync) {
  if (c.torn_tail && ::truncate(path.c_str(), static_cast<off_t>(c.good_bytes)) != 0)
    throw IoError(errno_message("cannot cut the torn end of the journal", path));
  JournalWriter w;
  w.fd_ = open_append(path);
  w.generation_ = c.generation;
  w.sync_ = sync;
  w.path_ = path;
  return w;
}

void JournalWriter::append(long seq, const LabelEdit& edit) {
  nlohmann::json j = edit.to_json();
  j["seq"] = seq;
  std::string line = j.dump() + "\n";
  // One write(2) per entry: a kill cannot leave half of one entry followed by another.
  ssize_t w;
  do {
    w = ::write(fd_, line.data(), line.size());
  } while (w < 0 && errno == EINTR);
  if (w != static_cast<ssize_t>(line.size())) {
    std::string msg = w < 0 ? errno_message("cannot append to the journal", path_)
                            : path_.string() + ": short write to the journal (disk full?)";
    // Cut a partial line off so that the journal stays whole.
    if (w > 0) {
      off_t end = ::lseek(fd_, 0, SEEK_END);
      if (end >= w && ::ftruncate(fd_, end - w) != 0) {}
    }
    throw IoError(msg);
  }
  if (sync_ && ::fdatasync(fd_) != 0) throw IoError(errno_message("cannot flush the journal", path_));
}

}  // namespace gd
