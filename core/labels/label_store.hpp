// The labels of one drive as the user edits them: labels.json (or, before the first save, the
// overtake_button runs), plus the journal replayed onto the generation it names. Every edit is
// durable in the journal before it takes effect; save is atomic and starts a new generation.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/drive/drive.hpp"
#include "core/drive/drive_lock.hpp"
#include "core/labels/journal.hpp"
#include "core/labels/segments.hpp"

namespace gd {

struct LabelStoreOptions {
  bool sync = true;  // fdatasync each journal entry (survives power loss, not only kills)
};

class LabelStore {
 public:
  // For editors: takes <drive>/.lock, replays the journal, cuts a torn tail. Throws InputError
  // (locked, unreadable labels.json) without touching any file.
  static LabelStore open_for_edit(const Drive& drive, Problems& problems, LabelStoreOptions options = {});
  // For readers (train, eval, info): the same labels, journal included, and nothing written.
  static LabelStore open_read_only(const Drive& drive, Problems& problems);
  // No labels and nothing read or written: for a drive folder that could not be opened.
  static LabelStore none(const std::filesystem::path& dir);
  // Low level, for tests and tools: the same with a drive folder and frame count.
  static LabelStore open(const std::filesystem::path& dir, long frame_count, const std::vector<bool>& overtake_button,
                         bool edit, Problems& problems, LabelStoreOptions options = {});

  const Segments& segments() const { return segments_; }
  long generation() const { return generation_; }  // of labels.json; 0 before the first save
  long edit_count() const { return edit_count_; }  // edits ever applied (saved + journaled)
  // The net edits since labels.json: the undo steps between the segments shown and the saved ones
  // (3 edits, 3 undos and 3 redos are 3; an edit and its undo are none), though the journal holds
  // every step. 0 when they net out (undone back to the saved segments): nothing to save then.
  long unsaved_edits() const;
  // The journal entries replayed when the store was opened (the edits a crash or a quit without
  // saving left), for the status line's "4 edits recovered from labels.journal".
  long replayed_edits() const { return replayed_; }
  bool dirty() const { return journal_seq_ > 0 && segments_ != saved_; }
  bool from_button() const { return generation_ == 0; }
  bool editable() const { return lock_.held(); }
  std::string hash() const;  // of the segments, for cache keys
  // Non-empty when labels.journal had unreadable lines: what was lost, what was replayed and where
  // the original is kept. For the status line (info prints it among the problems).
  const std::string& journal_warning() const { return journal_warning_; }

  // Applies an edit: journaled and flushed first, then in effect. Throws std::invalid_argument
  // when it does not apply and IoError when it cannot be journaled (nothing changes then).
  void apply(const LabelEdit& edit);
  bool can_redo() const { return !redo_.empty(); }
  std::string undo();  // returns what was undone ("" when nothing)
  std::string redo();
  // Writes labels.json (generation + 1) atomically, then a fresh journal for it.
  void save();

 private:
  void commit(const LabelEdit& edit, const Segments& next);
  void recover_corrupt_journal(JournalContents& j, const std::vector<const JournalEntry*>& replayed, long not_replayed,
                               bool edit, Problems& problems);
  struct Step {
    Segments before, after;
    std::string what;
  };

  std::filesystem::path dir_;
  long frame_count_ = 0;
  LabelStoreOptions options_;
  Segments segments_;
  Segments saved_;  // as labels.json (or the overtake button, before the first save) holds them
  long generation_ = 0, edit_count_ = 0, journal_seq_ = 0, replayed_ = 0;
  std::vector<Step> undo_, redo_;
  // Where the saved segments are in the undo history: saved_depth_ undo steps from the bottom,
  // then saved_offset_ steps along a branch that a new edit cut off (0 while they are reachable by
  // undo or redo). The net unsaved edits are the path between them and the current segments.
  std::size_t saved_depth_ = 0;
  long saved_offset_ = 0;
  DriveLock lock_;
  JournalWriter journal_;
  std::optional<JournalContents> pending_resume_;  // journal to continue on the first edit
  std::string journal_warning_;
};

}  // namespace gd
