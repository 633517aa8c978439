// The drives open in the review TUI: each Drive with its labels (opened for editing when its lock
// can be taken, read-only otherwise, with the reason), and its dataset's split. Builds the views'
// DriveState from them.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/drive/dataset.hpp"
#include "core/drive/drive.hpp"
#include "core/drive/drive_lock.hpp"
#include "core/gaze/estimated_gaze.hpp"
#include "core/labels/label_store.hpp"
#include "views/app_state.hpp"

namespace gd::app {

struct DriveSession {
  Drive drive;
  LabelStore labels;
  std::string split = "seen";
  std::string read_only_reason;  // empty when editable
  std::optional<std::filesystem::path> dataset_dir;
  std::unique_ptr<EstimatedGazeSource> estimated;  // the gaze network's maps (cache or model), or none
  // Why the folder could not be opened (its first error); empty for a drive that opened. Such a drive
  // has no frames and no labels: it is listed, greyed, with this reason.
  std::string open_error;
};

class ReviewSession {
 public:
  // Opens drives and datasets (a dataset opens all its drives, sorted by folder name). A drive with
  // bad frames opens with them marked (BadFrames::keep); one that cannot be opened at all is kept
  // with its open_error. Their problems are collected as warnings; throws InputError when no drive
  // could be opened.
  static ReviewSession open(const std::vector<std::filesystem::path>& paths, Problems& problems,
                            LabelStoreOptions options = {});

  std::vector<DriveSession>& drives() { return drives_; }
  const std::vector<DriveSession>& drives() const { return drives_; }
  ui::DriveState drive_state(std::size_t i) const;
  // The driving model named by the first dataset that names one.
  const std::optional<std::filesystem::path>& model_path() const { return model_; }
  std::optional<std::filesystem::path> gaze_model_path(std::size_t drive) const;
  // A read-only drive whose lock is free now (its other editor ended, even by kill -9: the kernel
  // drops a dead holder's lock) is opened for editing: true then. Otherwise its reason is renewed
  // (another holder, another pid). Cheap when the lock is still held: one open and one flock.
  bool retry_edit(std::size_t i, Problems& problems);
  // The status line's news of journals replayed at open ("T2_01: 4 edits recovered from
  // labels.journal (:w saves them)"; with several drives, their total); "" when nothing came back.
  std::string recovery_message() const;
  // Refreshes the label-derived fields of a drive's state after an edit or save.
  void sync_labels(std::size_t i, ui::DriveState& state) const;

 private:
  std::vector<DriveSession> drives_;
  std::optional<std::filesystem::path> model_;
  LabelStoreOptions options_;
};

}  // namespace gd::app
