// The controller's `:` command line and its modal keys (help, quit prompt, lists).
#include <curses.h>

#include <algorithm>
#include <cmath>

#include "app/tui/controller.hpp"
#include "app/tui/flags.hpp"
#include "core/util/csv.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"

namespace gd::app {

using ui::Action;

void Controller::run_command(const std::string& raw) {
  std::string line(trim(raw));
  if (line.empty()) return;
  history_.push_back(line);
  if (line == "w") { save_all(); return; }
  if (line == "q") { on_action(Action::quit); return; }
  if (line == "q!") { quit_ = true; return; }
  if (line == "wq" || line == "x") {
    save_all();
    if (!state_.any_unsaved()) on_action(Action::quit);  // still asks when jobs are running
    return;
  }
  if (line == "help" || line == "h") { state_.mode = ui::Mode::help; return; }
  if (line == "cancel") { cancel_jobs(); return; }
  if (line == "model revert") { retrain_.revert(session_drive()); return; }
  if (line == "retrain" || line.rfind("retrain ", 0) == 0) {
    int epochs = 2;
    std::string arg(trim(line.substr(7)));
    if (!arg.empty()) {
      auto v = arg.rfind("epochs=", 0) == 0 ? parse_int(arg.substr(7)) : std::nullopt;
      if (!v || *v < 1 || *v > 1000) { set_message("expected :retrain [epochs=N] with N in 1..1000, found '" + arg + "'", true); return; }
      epochs = static_cast<int>(*v);
    }
    retrain_.start(session_drive(), epochs, [this] {
      save_all();
      return !state_.any_unsaved();
    });
    return;
  }
  if (line == "worst" || line.rfind("worst ", 0) == 0) {
    std::string arg(trim(line.substr(5)));
    auto n = arg.empty() ? std::optional<long long>(20) : parse_int(arg);
    if (!n || *n < 1) { set_message("expected :worst N with N >= 1, found '" + arg + "'", true); return; }
    show_worst(static_cast<std::size_t>(*n));
    return;
  }
  if (auto frame = parse_int(line)) {
    move_to(*frame);
    if (*frame < 0 || *frame >= state_.drive()->frames)
      set_message("frame " + line + " is outside 0.." + std::to_string(state_.drive()->frames - 1) + "; went to the nearest", true);
    return;
  }
  if (line.rfind("t ", 0) == 0) {
    auto t = parse_double(line.substr(2));
    if (!t || !std::isfinite(*t)) { set_message("expected a time in seconds, found '" + line.substr(2) + "'", true); return; }
    move_to(session_drive().drive.frame_at_time(*t));
    return;
  }
  if (line.rfind("set ", 0) == 0) {
    std::string kv(trim(line.substr(4)));
    auto eq = kv.find('=');
    std::string key = kv.substr(0, eq), value = eq == std::string::npos ? "" : kv.substr(eq + 1);
    if (key == "export_dir" && !value.empty()) {
      state_.export_dir = value;
      set_message("export_dir=" + value);
      return;
    }
    if (key == "flag") {
      std::string why;
      if (!parse_flag_rules(value, &why)) { set_message("flag: " + why, true); return; }
      state_.flag_rule = value;
      set_message("f/F now jump to frames with " + value);
      return;
    }
    if (key == "mc") {
      auto t = parse_int(value);
      if (!t || *t < 1 || *t > 1000) { set_message("expected mc=T with T in 1..1000, found '" + value + "'", true); return; }
      predictions_.set_mc_passes(static_cast<int>(*t));
      predictions_.reload();
      set_message("MC passes T=" + value + ": the uncertainty is recomputed");
      return;
    }
    set_message("unknown setting '" + key + "' (known: export_dir=DIR, flag=RULE, mc=T)", true);
    return;
  }
  set_message("unknown command ':" + line + "' (? lists the commands)", true);
}

bool Controller::handle_command_key(int key) {
  std::string& buf = state_.command_line;
  if (key == 27) { state_.mode = ui::Mode::normal; return true; }
  if (key == '\n' || key == '\r' || key == KEY_ENTER) {
    state_.mode = ui::Mode::normal;
    std::string line = buf;
    buf.clear();
    run_command(line);
    return !quit_;
  }
  if (key == KEY_BACKSPACE || key == 127 || key == 8) {
    if (buf.empty()) { state_.mode = ui::Mode::normal; return true; }
    // Remove one UTF-8 character.
    do buf.pop_back(); while (!buf.empty() && (static_cast<unsigned char>(buf.back()) & 0xC0) == 0x80);
    return true;
  }
  if (key == KEY_UP || key == KEY_DOWN) {
    if (history_.empty()) return true;
    if (key == KEY_UP && history_pos_ > 0) --history_pos_;
    if (key == KEY_DOWN && history_pos_ < history_.size()) ++history_pos_;
    buf = history_pos_ < history_.size() ? history_[history_pos_] : "";
    return true;
  }
  if (key == 21) { buf.clear(); return true; }  // Ctrl-U
  if (key == '\t') { complete_command(); return true; }
  if (key >= 32 && key != 127 && key < KEY_MIN) buf += ui::utf8_encode(static_cast<char32_t>(key));
  return true;
}

// Tab: complete the command (or a setting's name) when one candidate fits, else list them.
void Controller::complete_command() {
  static const std::vector<std::string> commands = {"w", "q", "q!", "wq", "t ", "set ", "worst ", "retrain", "retrain epochs=",
                                                    "cancel", "model revert", "help"};
  static const std::vector<std::string> settings = {"set export_dir=", "set flag=", "set mc="};
  std::string& buf = state_.command_line;
  std::vector<std::string> hits;
  for (const auto* list : {&commands, &settings})
    for (const auto& c : *list)
      if (c.rfind(buf, 0) == 0 && c != buf) hits.push_back(c);
  if (hits.empty()) return;
  // The longest common prefix of the candidates.
  std::string prefix = hits[0];
  for (const auto& h : hits)
    while (h.rfind(prefix, 0) != 0) prefix.pop_back();
  if (prefix.size() > buf.size()) buf = prefix;
  if (hits.size() > 1) {
    std::string all;
    for (const auto& h : hits) all += (all.empty() ? "" : "  ") + std::string(trim(h));
    set_message(all);
  }
}

bool Controller::handle_list_key(int key) {
  ui::FrameList& l = state_.list;
  if (key == 27 || key == 'q') state_.mode = ui::Mode::normal;
  else if ((key == 'j' || key == KEY_DOWN) && l.selected + 1 < static_cast<int>(l.frames.size())) ++l.selected;
  else if ((key == 'k' || key == KEY_UP) && l.selected > 0) --l.selected;
  else if ((key == '\r' || key == '\n' || key == KEY_ENTER) && !l.frames.empty()) {
    state_.mode = ui::Mode::normal;
    move_to(l.frames[static_cast<std::size_t>(l.selected)]);
  }
  return true;
}

bool Controller::handle_help_key(int key) {
  if (key == 27 || key == '?' || key == 'q' || key == KEY_F(1)) state_.mode = ui::Mode::normal;
  else if (key == 'j' || key == KEY_DOWN) ++state_.help_scroll;
  else if ((key == 'k' || key == KEY_UP) && state_.help_scroll > 0) --state_.help_scroll;
  return true;
}

// y: save (when there are edits) and quit; n: quit without saving (only offered with edits: without,
// it goes back like Esc). Quitting cancels the running jobs (~Controller).
bool Controller::handle_quit_key(int key) {
  const bool unsaved = state_.any_unsaved();
  if (key == 'y' || key == 'Y') {
    if (unsaved) save_all();
    if (!state_.any_unsaved()) quit_ = true;
    else state_.mode = ui::Mode::normal;
  } else if ((key == 'n' || key == 'N') && unsaved) {
    quit_ = true;  // the edits stay in the journal and come back on the next open
  } else if (key == 27 || key == 'c' || key == 'n' || key == 'N') {
    state_.mode = ui::Mode::normal;
    set_message("not quitting");
  }
  return !quit_;
}

}  // namespace gd::app
