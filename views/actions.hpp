// The action table: every user action once, with its name and help text. The keymap turns keys
// into actions, and the help overlay is generated from the same table (as tig does).
#pragma once
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gd::ui {

#define GAZEDROP_ACTIONS(A)                                                         \
  A(step_back, "previous frame")                                                    \
  A(step_forward, "next frame")                                                     \
  A(back_10, "10 frames back")                                                      \
  A(forward_10, "10 frames forward")                                                \
  A(back_second, "1 s back")                                                        \
  A(forward_second, "1 s forward")                                                  \
  A(first_frame, "first frame")                                                     \
  A(last_frame, "last frame")                                                       \
  A(play_pause, "play / pause at the drive's fps")                                  \
  A(speed_up, "play faster")                                                        \
  A(slow_down, "play slower")                                                       \
  A(prev_segment, "previous segment")                                               \
  A(next_segment, "next segment")                                                   \
  A(flag_next, "next flagged frame (:set flag=var>p95, err>0.5, kl>1.5, diff>p95)") \
  A(flag_prev, "previous flagged frame")                                            \
  A(mark_start, "pending segment start at the cursor")                              \
  A(commit_overtake, "overtake segment from the pending start to the cursor")       \
  A(commit_exclude, "exclude from the pending start, cut out of overtakes")         \
  A(split_segment, "split the segment under the cursor at the cursor")              \
  A(move_start, "move the start of the segment under the cursor here")              \
  A(move_end, "move the end of the segment under the cursor here")                  \
  A(delete_segment, "delete the segment under the cursor")                          \
  A(toggle_kind, "toggle the segment's kind (overtake / exclude)")                  \
  A(undo, "undo")                                                                   \
  A(redo, "redo")                                                                   \
  A(export_frame, "export the frame's overlay PNG")                                 \
  A(export_segment, "export the segment's overlays and timeline")                   \
  A(next_drive, "next drive")                                                       \
  A(prev_drive, "previous drive")                                                   \
  A(zoom_in, "zoom the timeline in")                                                \
  A(zoom_out, "zoom the timeline out")                                              \
  A(toggle_heat, "real gaze heat map on / off")                                     \
  A(toggle_outline, "estimated gaze outline on / off")                              \
  A(toggle_trail, "gaze trail on / off")                                            \
  A(heat_fainter, "heat map fainter")                                               \
  A(heat_stronger, "heat map stronger")                                             \
  A(command, "command line (:w, :123, :set, :worst N, :compare, :retrain, :q)")     \
  A(help, "this help")                                                              \
  A(quit, "quit (asks when edits are unsaved)")                                     \
  A(redraw, "redraw the screen")

enum class Action {
#define GD_ACTION_ENUM(name, help) name,
  GAZEDROP_ACTIONS(GD_ACTION_ENUM)
#undef GD_ACTION_ENUM
};

struct ActionInfo {
  Action action;
  const char* name;
  const char* help;
};
const std::vector<ActionInfo>& action_table();
std::optional<Action> action_from_name(const std::string& name);
const char* action_name(Action a);

// The keys of the help overlay, the frame list and the quit prompt, and Esc in normal mode: the same
// few actions in each, looked up by mode (docs/review-tui.md lists them).
// close: close the help or the list, leave the quit prompt, clear the count and the pending start;
// down / up: scroll the help, select in the list; choose: go to the list's selected frame;
// yes: save the edits and quit; no: quit without saving (the edits stay in the journal), and with
// nothing unsaved go back.
#define GAZEDROP_MODAL_ACTIONS(M) M(close) M(down) M(up) M(choose) M(yes) M(no)

enum class ModalAction {
#define GD_MODAL_ENUM(name) name,
  GAZEDROP_MODAL_ACTIONS(GD_MODAL_ENUM)
#undef GD_MODAL_ENUM
};

enum class Mode;  // views/app_state.hpp

// Key codes are ncurses' (chars, KEY_* constants); names are for help and the config file.
std::string key_name(int key);
std::optional<int> key_from_name(const std::string& name);

class Keymap {
 public:
  static Keymap defaults();
  std::optional<Action> lookup(int key) const;
  // Binds a key; returns the action it was bound to before, if any.
  std::optional<Action> bind(int key, Action a);
  void unbind(int key);
  std::vector<int> keys_for(Action a) const;
  // The keys of a mode other than the normal one's actions (Enter is '\n': the caller maps '\r'
  // and KEY_ENTER to it).
  std::optional<ModalAction> lookup(Mode mode, int key) const;
  void bind(Mode mode, int key, ModalAction a);
  // Every (mode, key) bound to a modal action, in key order per mode.
  std::vector<std::pair<Mode, int>> modal_keys() const;

 private:
  std::map<int, Action> keys_;
  std::map<std::pair<Mode, int>, ModalAction> modal_;
};

}  // namespace gd::ui
