#include "core/labels/label_store.hpp"

#include "core/util/fs.hpp"
#include "core/util/hash.hpp"
#include "core/util/json_file.hpp"

namespace gd {

namespace fs = std::filesystem;

static Segments read_labels_json(const fs::path& path, long frame_count, long& generation, long& edit_count,
                                 Problems& problems) {
  Problems local;
  JsonFile f = JsonFile::read(path, local);
  Segments segs;
  if (f.ok()) {
    std::string format = f.string_field("format", true);
    if (!format.empty() && format != "gazedrop-labels/1")
      local.error(f.path(), f.line_of("format"), "format", "expected 'gazedrop-labels/1', found '" + format + "'");
    constexpr long long kMaxCount = 1LL << 53;  // a counter, exact as a JSON number everywhere
    generation = static_cast<long>(f.integer_field("generation", true, 1, kMaxCount, 1));
    edit_count = static_cast<long>(f.integer_field("edit_count", false, 0, kMaxCount, 0));
    if (!f.json().contains("segments") || !f.json()["segments"].is_array()) {
      local.error(f.path(), f.line_of("segments"), "segments", "expected an array of {kind, start, end}");
    } else {
      std::size_t i = 0;
      for (const auto& s : f.json()["segments"]) {
        std::string field = "segments[" + std::to_string(i++) + "]";
        try {
          LabelEdit e = LabelEdit::from_json({{"op", "add"}, {"target", s}});
          const Segment& seg = e.target;
          if (seg.start < 0 || seg.end > frame_count || seg.start >= seg.end)
            local.error(f.path(), f.line_of("segments"), field,
                        "expected start < end within 0.." + std::to_string(frame_count) + ", found " + s.dump());
          else
            segs.push_back(seg);
        } catch (const std::invalid_argument& e) {
          local.error(f.path(), f.line_of("segments"), field, e.what());
        }
      }
    }
  }
  problems.append(local);
  if (local.has_errors()) throw InputError(local);
  return normalise(std::move(segs));
}

LabelStore LabelStore::open_for_edit(const Drive& drive, Problems& problems, LabelStoreOptions options) {
  std::vector<bool> button;
  for (const auto& r : drive.frames()) button.push_back(r.overtake_button);
  return open(drive.path(), drive.frame_count(), button, true, problems, options);
}

LabelStore LabelStore::open_read_only(const Drive& drive, Problems& problems) {
  std::vector<bool> button;
  for (const auto& r : drive.frames()) button.push_back(r.overtake_button);
  return open(drive.path(), drive.frame_count(), button, false, problems);
}

// labels.journal.orphan, or the first free labels.journal.orphan-N when an earlier one is kept:
// a journal set aside is never replaced (docs/drive-format.md).
static fs::path orphan_copy_path(const fs::path& dir) {
  std::error_code ec;
  fs::path p = dir / "labels.journal.orphan";
  for (int n = 2; fs::exists(p, ec) || fs::is_symlink(p, ec); ++n)
    p = dir / ("labels.journal.orphan-" + std::to_string(n));
  return p;
}

LabelStore LabelStore::none(const fs::path& dir) {
  LabelStore s;
  s.dir_ = dir;
  return s;
}

LabelStore LabelStore::open(const fs::path& dir, long frame_count, const std::vector<bool>& button, bool edit,
                            Problems& problems, LabelStoreOptions options) {
  LabelStore s;
  s.dir_ = dir;
  s.frame_count_ = frame_count;
  s.options_ = options;
  if (edit) s.lock_ = DriveLock::acquire(dir);
  fs::path labels = dir / "labels.json";
  std::error_code ec;
  if (fs::exists(labels, ec)) {
    s.segments_ = read_labels_json(labels, frame_count, s.generation_, s.edit_count_, problems);
  } else {
    s.segments_ = normalise(segments_from_button(button));
  }
  s.saved_ = s.segments_;
  fs::path jpath = dir / "labels.journal";
  JournalContents j = read_journal(jpath, problems);
  if (!j.exists) return s;
  if (j.generation != s.generation_) {
    if (j.generation >= 0 && j.generation < s.generation_)
      return s;  // already saved: replaying it would apply edits twice
    // An editor holds the drive's lock, so the free name found here stays free until the rename.
    const fs::path orphan = edit ? orphan_copy_path(dir) : fs::path();
    problems.warning(jpath.string(), 1, "generation",
                     "expected generation " + std::to_string(s.generation_) + " (labels.json), found " +
                         std::to_string(j.generation) + "; its edits were not replayed" +
                         (edit ? " and the file is kept as " + orphan.filename().string() : ""));
    if (edit) {
      fs::rename(jpath, orphan, ec);
      if (ec) throw IoError(jpath.string() + ": cannot set the orphan journal aside: " + ec.message());
    }
    return s;
  }
  std::vector<const JournalEntry*> replayed;
  long not_replayed = 0;
  for (const auto& entry : j.entries) {
    try {
      Segments next = apply_edit(s.segments_, entry.edit, frame_count);
      s.commit(entry.edit, next);
      replayed.push_back(&entry);
      ++s.replayed_;
    } catch (const std::invalid_argument& e) {
      ++not_replayed;
      problems.warning(jpath.string(), entry.line, "seq " + std::to_string(entry.seq),
                       std::string("edit not replayed: ") + e.what());
    }
    s.journal_seq_ = entry.seq;
  }
  if (j.corrupt) s.recover_corrupt_journal(j, replayed, not_replayed, edit, problems);
  s.pending_resume_ = j;
  return s;
}

// The first free labels.journal.corrupt-N: an earlier copy is never replaced.
static fs::path corrupt_copy_path(const fs::path& dir) {
  std::error_code ec;
  for (int n = 1;; ++n) {
    fs::path p = dir / ("labels.journal.corrupt-" + std::to_string(n));
    if (!fs::exists(p, ec)) return p;
  }
}

void LabelStore::recover_corrupt_journal(JournalContents& j, const std::vector<const JournalEntry*>& replayed,
                                         long not_replayed, bool edit, Problems& problems) {
  const fs::path jpath = dir_ / "labels.journal";
  std::string lines;
  for (std::size_t i = 0; i < j.bad_lines.size() && i < 5; ++i)
    lines += (i ? ", " : "") + std::to_string(j.bad_lines[i]);
  if (j.bad_lines.size() > 5) lines += ", ...";
  // Most important first: a status line shows only its start.
  const std::string lost = std::to_string(j.bad_lines.size()) + " unreadable line" +
                           (j.bad_lines.size() == 1 ? "" : "s") + " (" + lines + "): those edits are lost";
  const std::string rest = std::to_string(replayed.size()) + " other edits replayed" +
                           (not_replayed ? ", " + std::to_string(not_replayed) + " that no longer apply skipped" : "");
  if (!edit) {
    journal_warning_ = lost + "; " + rest;
    problems.warning(jpath.string(), j.bad_lines.front(), "",
                     journal_warning_ + " (read-only: the journal is left as it is)");
    return;
  }
  // Keep the original byte for byte, then replace the journal by the edits that were replayed, so
  // that the labels on screen, the journal and the next save agree.
  const fs::path copy = corrupt_copy_path(dir_);
  journal_warning_ = lost + "; the original is kept as " + copy.filename().string() + "; " + rest;
  atomic_write_file(copy, read_file(jpath));
  std::string text = nlohmann::json({{"format", "gazedrop-journal/1"}, {"generation", generation_}}).dump() + "\n";
  long seq = 0;
  for (const JournalEntry* e : replayed) {
    nlohmann::json line = e->edit.to_json();
    line["seq"] = ++seq;
    text += line.dump() + "\n";
  }
  atomic_write_file(jpath, text);
  journal_seq_ = seq;
  problems.warning(jpath.string(), j.bad_lines.front(), "", journal_warning_);
  j.good_bytes = text.size();
  j.torn_tail = false;
  j.corrupt = false;
}

std::string LabelStore::hash() const {
  Fnv64 h;
  for (const auto& seg : segments_) {
    h.add_value(static_cast<int>(seg.kind));
    h.add_value(seg.start);
    h.add_value(seg.end);
  }
  return h.hex();
}

void LabelStore::commit(const LabelEdit& edit, const Segments& next) {
  bool is_undo = edit.op == LabelEdit::Op::restore && edit.label == "undo";
  bool is_redo = edit.op == LabelEdit::Op::restore && edit.label == "redo";
  if (is_undo && !undo_.empty() && undo_.back().before == next) {
    redo_.push_back(undo_.back());
    undo_.pop_back();
  } else if (is_redo && !redo_.empty() && redo_.back().after == next) {
    undo_.push_back(redo_.back());
    redo_.pop_back();
  } else if (is_undo && undo_.empty()) {
    // Only in a replay: the undo of an edit from before the journal began (saved earlier). The
    // history gains a step below its bottom, which redo can take again.
    redo_.push_back({next, segments_, "an edit from before the last save"});
    ++saved_depth_;
  } else {
    if (undo_.size() < saved_depth_) {  // the saved segments were among the redo steps cut off here
      saved_offset_ += static_cast<long>(saved_depth_ - undo_.size());
      saved_depth_ = undo_.size();
    }
    undo_.push_back({segments_, next, edit.describe()});
    redo_.clear();
  }
  segments_ = next;
  ++edit_count_;
}

void LabelStore::apply(const LabelEdit& edit) {
  if (!editable()) throw std::logic_error("labels opened read-only");
  Segments next = apply_edit(segments_, edit, frame_count_);
  if (next == segments_) throw std::invalid_argument("nothing changes: " + edit.describe());
  if (!journal_.is_open()) {
    fs::path jpath = dir_ / "labels.journal";
    if (pending_resume_ && pending_resume_->generation == generation_)
      journal_ = JournalWriter::resume(jpath, *pending_resume_, options_.sync);
    else
      journal_ = JournalWriter::create(jpath, generation_, options_.sync);
    pending_resume_.reset();
  }
  journal_.append(journal_seq_ + 1, edit);  // durable first ...
  ++journal_seq_;
  commit(edit, next);  // ... then in effect
}

long LabelStore::unsaved_edits() const {
  if (!dirty()) return 0;
  const long depth = static_cast<long>(undo_.size()), saved = static_cast<long>(saved_depth_);
  return (depth > saved ? depth - saved : saved - depth) + saved_offset_;
}

std::string LabelStore::undo() {
  if (undo_.empty()) return "";
  std::string what = undo_.back().what;
  apply(LabelEdit::restore(undo_.back().before, "undo"));
  return what;
}

std::string LabelStore::redo() {
  if (redo_.empty()) return "";
  std::string what = redo_.back().what;
  apply(LabelEdit::restore(redo_.back().after, "redo"));
  return what;
}

void LabelStore::save() {
  if (!editable()) throw std::logic_error("labels opened read-only");
  nlohmann::ordered_json j = {{"format", "gazedrop-labels/1"},
                              {"generation", generation_ + 1},
                              {"edit_count", edit_count_},
                              {"segments", segments_to_json(segments_)}};
  atomic_write_file(dir_ / "labels.json", j.dump(2) + "\n");
  ++generation_;
  journal_seq_ = 0;
  saved_ = segments_;
  saved_depth_ = undo_.size();
  saved_offset_ = 0;
  // The old journal names the old generation, so a crash before this line replays nothing twice.
  journal_ = JournalWriter::create(dir_ / "labels.journal", generation_, options_.sync);
  pending_resume_.reset();
}

}  // namespace gd
