// The controller's `:` command line and its modal keys (help, quit prompt, lists).
#include <curses.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "app/tui/controller.hpp"
#include "app/tui/flags.hpp"
#include "core/util/csv.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "views/commands.hpp"

namespace gd::app {

using ui::Action;

void Controller::run_command(const std::string& raw) {
  std::string line(trim(raw));
  if (line.empty()) return;
  history_.push_back(line);
  auto parsed = ui::parse_command(line);
  if (!parsed) {
    set_message("unknown command ':" + line + "' (? lists the commands)", true);
    return;
  }
  const std::string& args = parsed->args;
  // A drive that could not be opened has no frames to go to, list, split or train on.
  const ui::Command c = parsed->command;
  if (!state_.drive()->open_error.empty() &&
      (c == ui::Command::go_to_frame || c == ui::Command::go_to_time || c == ui::Command::worst ||
       c == ui::Command::split || c == ui::Command::retrain)) {
    set_message(state_.drive()->name + " cannot be opened: " + state_.drive()->open_error, true);
    return;
  }
  switch (parsed->command) {
    case ui::Command::save:
      save_all();
      break;
    case ui::Command::quit:
      on_action(Action::quit);
      break;
    case ui::Command::force_quit:
      quit_ = true;
      break;
    case ui::Command::save_quit:
      save_all();
      if (!state_.any_unsaved()) on_action(Action::quit);  // still asks when jobs are running
      break;
    case ui::Command::help:
      state_.mode = ui::Mode::help;
      break;
    case ui::Command::cancel:
      cancel_jobs(std::string(trim(args)));
      break;
    case ui::Command::split:
      split_segment();
      break;
    case ui::Command::model_revert:
      retrain_.revert(session_drive());
      break;
    case ui::Command::model_accept:
      retrain_.accept();
      break;
    case ui::Command::model_reject:
      retrain_.reject();
      break;
    case ui::Command::compare: {
      std::string arg(trim(args));
      if (retrain_.awaiting_decision()) {
        set_message("the retrained model is compared with the old one: :model accept or :model reject first", true);
        return;
      }
      if (arg == "off") {
        if (!compare_.active())
          set_message("no model is compared");
        else
          load_compare(std::nullopt);
        return;
      }
      load_compare(std::filesystem::path(arg));
      break;
    }
    case ui::Command::retrain: {
      int epochs = 2;
      std::string arg(trim(args));
      if (!arg.empty()) {
        auto v = arg.rfind("epochs=", 0) == 0 ? parse_int(arg.substr(7)) : std::nullopt;
        if (!v || *v < 1 || *v > 1000) {
          set_message("expected :retrain [epochs=N] with N in 1..1000, found '" + arg + "'", true);
          return;
        }
        epochs = static_cast<int>(*v);
      }
      retrain_.start(session_drive(), epochs, [this] {
        save_all();
        return !state_.any_unsaved();
      });
      break;
    }
    case ui::Command::worst: {
      // `:worst`, `:worst 30`, `:worst 30 diff`, `:worst err`.
      std::istringstream in{std::string(trim(args))};
      std::optional<long long> n = 20;
      std::string rank = "var";
      for (std::string w; in >> w;) {
        if (w == "var" || w == "err" || w == "diff")
          rank = w;
        else if (auto k = parse_int(w); k && *k >= 1)
          n = k;
        else
          n.reset();
      }
      if (!n) {
        set_message("expected :worst [N] [var|err|diff] with N >= 1, found '" + args + "'", true);
        return;
      }
      if (rank == "diff" && !compare_.active()) {
        set_message(":worst diff ranks by |A - B|: compare a second model first (:compare MODEL)", true);
        return;
      }
      show_worst(static_cast<std::size_t>(*n), rank);
      break;
    }
    case ui::Command::go_to_frame: {
      const long long frame = *parse_int(args);
      move_to(frame);
      if (frame < 0 || frame >= state_.drive()->frames)
        set_message(
            "frame " + line + " is outside 0.." + std::to_string(state_.drive()->frames - 1) + "; went to the nearest",
            true);
      break;
    }
    case ui::Command::go_to_time: {
      auto t = parse_double(args);
      if (!t || !std::isfinite(*t)) {
        set_message("expected a time in seconds, found '" + args + "'", true);
        return;
      }
      move_to(session_drive().drive.frame_at_time(*t));
      break;
    }
    case ui::Command::set:
      run_setting(std::string(trim(args)));
      break;
  }
}

void Controller::run_setting(const std::string& kv) {
  auto eq = kv.find('=');
  std::string key = kv.substr(0, eq), value = eq == std::string::npos ? "" : kv.substr(eq + 1);
  auto setting = ui::setting_from_name(key);
  if (setting == ui::Setting::export_dir && !value.empty()) {
    state_.export_dir = value;
    set_message("export_dir=" + value);
    return;
  }
  if (setting == ui::Setting::flag) {
    std::string why;
    if (!parse_flag_rules(value, &why)) {
      set_message("flag: " + why, true);
      return;
    }
    state_.flag_rule = value;
    set_message("f/F now jump to frames with " + value);
    return;
  }
  if (setting == ui::Setting::mc) {
    auto t = parse_int(value);
    if (!t || *t < 1 || *t > 1000) {
      set_message("expected mc=T with T in 1..1000, found '" + value + "'", true);
      return;
    }
    predictions_.set_mc_passes(static_cast<int>(*t));
    predictions_.reload();
    compare_.set_mc_passes(static_cast<int>(*t));
    if (compare_.active()) compare_.reload();
    set_message("MC passes T=" + value + ": the uncertainty is recomputed");
    return;
  }
  std::string known;
  for (const auto& s : ui::setting_table()) known += (known.empty() ? "" : ", ") + std::string(s.name) + "=" + s.value;
  set_message("unknown setting '" + key + "' (known: " + known + ")", true);
}

bool Controller::handle_command_key(int key) {
  std::string& buf = state_.command_line;
  if (key == 27) {
    state_.mode = ui::Mode::normal;
    return true;
  }
  if (key == '\n' || key == '\r' || key == KEY_ENTER) {
    state_.mode = ui::Mode::normal;
    std::string line = buf;
    buf.clear();
    run_command(line);
    return !quit_;
  }
  if (key == KEY_BACKSPACE || key == 127 || key == 8) {
    if (buf.empty()) {
      state_.mode = ui::Mode::normal;
      return true;
    }
    // Remove one UTF-8 character.
    do buf.pop_back();
    while (!buf.empty() && (static_cast<unsigned char>(buf.back()) & 0xC0) == 0x80);
    return true;
  }
  if (key == KEY_UP || key == KEY_DOWN) {
    if (history_.empty()) return true;
    if (key == KEY_UP && history_pos_ > 0) --history_pos_;
    if (key == KEY_DOWN && history_pos_ < history_.size()) ++history_pos_;
    buf = history_pos_ < history_.size() ? history_[history_pos_] : "";
    return true;
  }
  if (key == 21) {
    buf.clear();
    return true;
  }  // Ctrl-U
  if (key == '\t') {
    complete_command();
    return true;
  }
  if (key >= 32 && key != 127 && key < KEY_MIN) buf += ui::utf8_encode(static_cast<char32_t>(key));
  return true;
}

// Tab: complete the command (or a setting's name) when one candidate fits, else list them.
void Controller::complete_command() {
  static const std::vector<std::string> candidates = ui::command_completions();
  std::string& buf = state_.command_line;
  std::vector<std::string> hits;
  for (const auto& c : candidates)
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

namespace {
// Enter arrives as '\n', '\r' or KEY_ENTER; the keymap knows it as '\n'.
int modal_key(int key) { return key == '\r' || key == KEY_ENTER ? '\n' : key; }
}  // namespace

bool Controller::handle_list_key(int key) {
  ui::FrameList& l = state_.list;
  auto a = keymap_.lookup(ui::Mode::list, modal_key(key));
  if (!a) return true;
  switch (*a) {
    case ui::ModalAction::close:
      state_.mode = ui::Mode::normal;
      break;
    case ui::ModalAction::down:
      if (l.selected + 1 < static_cast<int>(l.frames.size())) ++l.selected;
      break;
    case ui::ModalAction::up:
      if (l.selected > 0) --l.selected;
      break;
    case ui::ModalAction::choose:
      if (l.frames.empty()) break;
      state_.mode = ui::Mode::normal;
      move_to(l.frames[static_cast<std::size_t>(l.selected)]);
      break;
    case ui::ModalAction::yes:
    case ui::ModalAction::no:
      break;
  }
  return true;
}

bool Controller::handle_help_key(int key) {
  auto a = keymap_.lookup(ui::Mode::help, modal_key(key));
  if (!a) return true;
  switch (*a) {
    case ui::ModalAction::close:
      state_.mode = ui::Mode::normal;
      break;
    case ui::ModalAction::down:
      ++state_.help_scroll;
      break;
    case ui::ModalAction::up:
      if (state_.help_scroll > 0) --state_.help_scroll;
      break;
    case ui::ModalAction::choose:
    case ui::ModalAction::yes:
    case ui::ModalAction::no:
      break;
  }
  return true;
}

// yes: save (when there are edits) and quit; no: quit without saving (only offered with edits: without,
// it goes back like Esc). Quitting cancels the running jobs (~Controller).
bool Controller::handle_quit_key(int key) {
  const bool unsaved = state_.any_unsaved();
  auto a = keymap_.lookup(ui::Mode::confirm_quit, modal_key(key));
  if (!a) return true;
  if (*a == ui::ModalAction::yes) {
    if (unsaved) save_all();
    if (!state_.any_unsaved())
      quit_ = true;
    else
      state_.mode = ui::Mode::normal;
  } else if (*a == ui::ModalAction::no && unsaved) {
    quit_ = true;  // the edits stay in the journal and come back on the next open
  } else if (*a == ui::ModalAction::close || *a == ui::ModalAction::no) {
    state_.mode = ui::Mode::normal;
    set_message("not quitting");
  }
  return !quit_;
}

}  // namespace gd::app
