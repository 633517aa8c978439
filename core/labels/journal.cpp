#include "core/labels/journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <optional>

#include "core/util/csv.hpp"
#include "core/util/fs.hpp"
#include "core/util/json_parse.hpp"

namespace gd {

namespace fs = std::filesystem;

// The journal grows by one short line per edit; a file far larger than any session makes is not one.
constexpr std::uint64_t kMaxJournalBytes = 256u << 20;
constexpr long kMaxSeq = 1'000'000'000'000'000;

JournalContents read_journal(const fs::path& path, Problems& problems) {
  JournalContents c;
  std::error_code ec;
  if (!fs::exists(path, ec)) return c;
  // A FIFO would block the reader, a link to /dev/zero feed it for ever: only a file is a journal.
  if (!fs::is_regular_file(path, ec))
    throw InputError(path.string(), 0, "",
                     std::string("expected the labels' journal, a regular file, found ") +
                         (fs::is_fifo(path, ec)        ? "a FIFO"
                          : fs::is_directory(path, ec) ? "a folder"
                                                       : "a device or another special file") +
                         "; move it away (the labels are labels.json, else the overtake button)");
  c.exists = true;
  std::string text = read_file(path, kMaxJournalBytes);
  const std::string file = path.string();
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
    pos = nl + 1;
    std::optional<nlohmann::json> j;
    try {
      j = parse_json(l, file, line);
    } catch (const InputError& e) {
      for (auto p : e.problems().items()) {
        p.severity = Severity::warning;
        problems.add(p);
      }
    }
    if (j && !j->is_object()) {
      problems.warning(file, line, "", "expected a JSON object, found " + describe_field(l));
      j.reset();
    }
    if (line == 1) {
      // == on the json value, not value("format", ""), which throws when "format" is not a string.
      if (j && j->contains("format") && (*j)["format"] == "gazedrop-journal/1" && j->contains("generation") &&
          (*j)["generation"].is_number_integer()) {
        c.generation = (*j)["generation"].get<long>();
        c.good_bytes = pos;
        continue;
      }
      if (j)
        problems.warning(file, line, "header",
                         "expected {\"format\": \"gazedrop-journal/1\", \"generation\": G}, found " +
                             describe_field(l.substr(0, 60)));
      // Without its header the journal extends no known generation: nothing in it can be replayed.
      c.generation = -1;
      c.corrupt = true;
      c.bad_lines.push_back(line);
      break;
    }
    bool ok = j.has_value();
    if (ok) {
      try {
        if (!j->contains("seq") || !(*j)["seq"].is_number_integer())
          throw std::invalid_argument("seq: expected an integer");
        long seq = (*j)["seq"].get<long>();
        // Far above any session's edits, and far enough below LONG_MAX that seq + 1 cannot overflow.
        if (seq > kMaxSeq)
          throw std::invalid_argument("seq: expected at most " + std::to_string(kMaxSeq) + ", found " +
                                      std::to_string(seq));
        LabelEdit e = LabelEdit::from_json(*j);
        if (seq < expected_seq) {
          problems.warning(file, line, "seq",
                           "expected " + std::to_string(expected_seq) + ", found " + std::to_string(seq) +
                               " (a repeated entry, skipped)");
        } else {
          if (seq != expected_seq && c.bad_lines.empty())
            problems.warning(file, line, "seq",
                             "expected " + std::to_string(expected_seq) + ", found " + std::to_string(seq));
          c.entries.push_back({seq, line, std::move(e)});
          expected_seq = seq + 1;
        }
      } catch (const std::invalid_argument& e) {
        problems.warning(file, line, "", e.what());
        ok = false;
      } catch (const nlohmann::json::exception& e) {
        problems.warning(file, line, "", std::string("expected a journal entry, found ") + e.what());
        ok = false;
      }
    }
    if (!ok) {
      c.corrupt = true;
      c.bad_lines.push_back(line);
      ++expected_seq;  // the unreadable line held one edit (the next sequence number is not reported again)
      continue;
    }
    if (c.bad_lines.empty()) c.good_bytes = pos;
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
      if (end >= w && ::ftruncate(fd_, end - w) != 0) {
      }
    }
    throw IoError(msg);
  }
  if (sync_ && ::fdatasync(fd_) != 0) throw IoError(errno_message("cannot flush the journal", path_));
}

}  // namespace gd
