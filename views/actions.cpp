#include "views/actions.hpp"

#include <curses.h>

#include <algorithm>

#include "views/app_state.hpp"

namespace gd::ui {

const std::vector<ActionInfo>& action_table() {
  static const std::vector<ActionInfo> table = {
#define GD_ACTION_INFO(name, help) {Action::name, #name, help},
      GAZEDROP_ACTIONS(GD_ACTION_INFO)
#undef GD_ACTION_INFO
  };
  return table;
}

std::optional<Action> action_from_name(const std::string& name) {
  for (const auto& a : action_table())
    if (name == a.name) return a.action;
  return std::nullopt;
}

const char* action_name(Action a) { return action_table()[static_cast<std::size_t>(a)].name; }

namespace {
constexpr int ctrl(char c) { return c & 0x1f; }

struct NamedKey {
  int key;
  const char* name;
};
const NamedKey kNamed[] = {
    {KEY_LEFT, "Left"},  {KEY_RIGHT, "Right"},         {KEY_UP, "Up"},     {KEY_DOWN, "Down"},
    {KEY_PPAGE, "PgUp"}, {KEY_NPAGE, "PgDn"},          {KEY_HOME, "Home"}, {KEY_END, "End"},
    {'\t', "Tab"},       {KEY_BTAB, "S-Tab"},          {' ', "Space"},     {'\n', "Enter"},
    {27, "Esc"},         {KEY_BACKSPACE, "Backspace"}, {KEY_DC, "Delete"}, {KEY_F(1), "F1"},
};
}  // namespace

std::string key_name(int key) {
  for (const auto& k : kNamed)
    if (k.key == key) return k.name;
  if (key >= 1 && key <= 26 && key != '\t' && key != '\n')
    return std::string("Ctrl-") + static_cast<char>('a' + key - 1);
  if (key > 32 && key < 127) return std::string(1, static_cast<char>(key));
  return "key" + std::to_string(key);
}

std::optional<int> key_from_name(const std::string& name) {
  for (const auto& k : kNamed)
    if (name == k.name) return k.key;
  if (name.size() == 6 && name.rfind("Ctrl-", 0) == 0 && name[5] >= 'a' && name[5] <= 'z') return ctrl(name[5]);
  if (name.size() == 1 && name[0] > 32 && name[0] < 127) return name[0];
  return std::nullopt;
}

Keymap Keymap::defaults() {
  Keymap m;
  auto b = [&](Action a, std::initializer_list<int> keys) {
    for (int k : keys) m.bind(k, a);
  };
  b(Action::step_back, {'h', KEY_LEFT});
  b(Action::step_forward, {'l', KEY_RIGHT});
  b(Action::back_10, {'H'});
  b(Action::forward_10, {'L'});
  b(Action::back_second, {KEY_PPAGE});
  b(Action::forward_second, {KEY_NPAGE});
  b(Action::first_frame, {'g', KEY_HOME});
  b(Action::last_frame, {'G', KEY_END});
  b(Action::play_pause, {' '});
  b(Action::speed_up, {'+'});
  b(Action::slow_down, {'-'});
  b(Action::prev_segment, {'['});
  b(Action::next_segment, {']'});
  b(Action::flag_next, {'f'});
  b(Action::flag_prev, {'F'});
  b(Action::mark_start, {'i'});
  b(Action::commit_overtake, {'o'});
  b(Action::commit_exclude, {'X'});
  b(Action::split_segment, {'s'});
  b(Action::move_start, {'I'});
  b(Action::move_end, {'O'});
  b(Action::delete_segment, {'x'});
  b(Action::toggle_kind, {'k'});
  b(Action::undo, {'u'});
  b(Action::redo, {ctrl('r')});
  b(Action::export_frame, {'e'});
  b(Action::export_segment, {'E'});
  b(Action::next_drive, {'\t'});
  b(Action::prev_drive, {KEY_BTAB});
  b(Action::zoom_in, {'z'});
  b(Action::zoom_out, {'Z'});
  b(Action::toggle_heat, {'m'});
  b(Action::toggle_outline, {'n'});
  b(Action::toggle_trail, {'t'});
  b(Action::heat_fainter, {'<'});
  b(Action::heat_stronger, {'>'});
  b(Action::command, {':'});
  b(Action::help, {'?', KEY_F(1)});
  b(Action::quit, {'q'});
  b(Action::redraw, {ctrl('l')});
  auto modal = [&](Mode mode, ModalAction a, std::initializer_list<int> keys) {
    for (int k : keys) m.bind(mode, k, a);
  };
  modal(Mode::normal, ModalAction::close, {27});
  modal(Mode::help, ModalAction::close, {27, '?', 'q', KEY_F(1)});
  modal(Mode::help, ModalAction::down, {'j', KEY_DOWN});
  modal(Mode::help, ModalAction::up, {'k', KEY_UP});
  modal(Mode::list, ModalAction::close, {27, 'q'});
  modal(Mode::list, ModalAction::down, {'j', KEY_DOWN});
  modal(Mode::list, ModalAction::up, {'k', KEY_UP});
  modal(Mode::list, ModalAction::choose, {'\n'});
  modal(Mode::confirm_quit, ModalAction::yes, {'y', 'Y'});
  modal(Mode::confirm_quit, ModalAction::no, {'n', 'N'});
  modal(Mode::confirm_quit, ModalAction::close, {27, 'c'});
  return m;
}

std::optional<Action> Keymap::lookup(int key) const {
  auto it = keys_.find(key);
  if (it == keys_.end()) return std::nullopt;
  return it->second;
}

std::optional<Action> Keymap::bind(int key, Action a) {
  std::optional<Action> before = lookup(key);
  keys_[key] = a;
  return before;
}

void Keymap::unbind(int key) { keys_.erase(key); }

std::optional<ModalAction> Keymap::lookup(Mode mode, int key) const {
  auto it = modal_.find({mode, key});
  if (it == modal_.end()) return std::nullopt;
  return it->second;
}

void Keymap::bind(Mode mode, int key, ModalAction a) { modal_[{mode, key}] = a; }

std::vector<std::pair<Mode, int>> Keymap::modal_keys() const {
  std::vector<std::pair<Mode, int>> out;
  for (const auto& [k, v] : modal_) out.push_back(k);
  return out;
}

std::vector<int> Keymap::keys_for(Action a) const {
  std::vector<int> out;
  for (const auto& [k, v] : keys_)
    if (v == a) out.push_back(k);
  // Letters first, then named keys, so the help reads "h Left".
  std::stable_sort(out.begin(), out.end(), [](int x, int y) { return (x < 128) > (y < 128); });
  return out;
}

}  // namespace gd::ui
