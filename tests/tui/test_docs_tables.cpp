// docs/review-tui.md lists exactly the keys of the default keymap (normal and modal) and the
// commands of the command table: a key or command added to one and not the other fails here.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "views/actions.hpp"
#include "views/app_state.hpp"
#include "views/commands.hpp"

using namespace gd::ui;

namespace {

std::string read_doc() {
  std::ifstream f(std::string(GAZEDROP_TESTDATA) + "/../../docs/review-tui.md");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(' '), b = s.find_last_not_of(' ');
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// The body rows (cells trimmed) of the tables in the section under "## heading".
std::vector<std::vector<std::string>> table_rows(const std::string& doc, const std::string& heading) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(doc);
  std::string line;
  bool inside = false, header_next = true;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) inside = line == "## " + heading;
    if (!inside) continue;
    if (line.empty() || line[0] != '|') {
      header_next = true;
      continue;
    }
    if (header_next) {
      header_next = false;
      continue;
    }  // the header row
    if (line.find("---") != std::string::npos) continue;
    std::vector<std::string> cells;
    std::string cell;
    const std::string body = line.substr(1);
    for (std::size_t i = 0; i < body.size(); ++i) {
      if (body[i] == '\\' && i + 1 < body.size() && body[i + 1] == '|') {  // an escaped pipe inside a cell
        cell += body[++i];
      } else if (body[i] == '|') {
        cells.push_back(trim(cell));
        cell.clear();
      } else {
        cell += body[i];
      }
    }
    rows.push_back(cells);
  }
  return rows;
}

std::vector<std::string> code_spans(const std::string& cell) {
  std::vector<std::string> out;
  for (std::size_t a = cell.find('`'); a != std::string::npos; a = cell.find('`', a + 1)) {
    const std::size_t b = cell.find('`', a + 1);
    if (b == std::string::npos) break;
    out.push_back(cell.substr(a + 1, b - a - 1));
    a = b;
  }
  return out;
}

std::string mode_name(Mode m) {
  switch (m) {
    case Mode::normal:
      return "normal";
    case Mode::help:
      return "help";
    case Mode::list:
      return "list";
    case Mode::confirm_quit:
      return "quit prompt";
    case Mode::command:
      return "command";
  }
  return "?";
}

}  // namespace

TEST(DocsTables, TheKeysAreTheKeymaps) {
  const Keymap k = Keymap::defaults();
  std::set<std::string> bound, documented;
  for (const auto& a : action_table())
    for (int key : k.keys_for(a.action)) bound.insert(key_name(key));
  std::set<std::pair<std::string, std::string>> modal_bound, modal_documented;
  for (const auto& [mode, key] : k.modal_keys()) modal_bound.insert({mode_name(mode), key_name(key)});
  const auto rows = table_rows(read_doc(), "Keys");
  ASSERT_FALSE(rows.empty());
  for (const auto& row : rows) {
    ASSERT_GE(row.size(), 2u);
    for (const auto& key : code_spans(row[0])) {
      if (row.size() == 2)
        documented.insert(key);
      else
        modal_documented.insert({row[1], key});
    }
  }
  EXPECT_EQ(documented, bound);
  EXPECT_EQ(modal_documented, modal_bound);
}

TEST(DocsTables, TheCommandsAreTheCommandTable) {
  std::set<std::string> table, documented;
  for (const auto& c : command_table()) {
    if (c.command == Command::set) {
      for (const auto& s : setting_table()) table.insert(setting_usage(s));
      continue;
    }
    table.insert(command_usage(c));
    if (*c.alias) table.insert(std::string(":") + c.alias);
  }
  const auto rows = table_rows(read_doc(), "Commands");
  ASSERT_FALSE(rows.empty());
  for (const auto& row : rows)
    for (const auto& span : code_spans(row.at(0)))
      if (!span.empty() && span[0] == ':') documented.insert(span);
  EXPECT_EQ(documented, table);
}

TEST(CommandTable, DispatchCompletionAndHelpComeFromIt) {
  EXPECT_EQ(parse_command("x")->command, Command::save_quit);
  EXPECT_EQ(parse_command("q!")->command, Command::force_quit);
  EXPECT_EQ(parse_command("123")->command, Command::go_to_frame);
  EXPECT_EQ(parse_command("t 12.5")->args, "12.5");
  EXPECT_EQ(parse_command("worst")->command, Command::worst);
  EXPECT_EQ(parse_command("retrain epochs=3")->args, "epochs=3");
  EXPECT_FALSE(parse_command("t"));    // a time is needed
  EXPECT_FALSE(parse_command("set"));  // so is a setting
  EXPECT_FALSE(parse_command("q x"));
  const auto c = command_completions();
  for (const char* want : {"w", "q!", "t ", "worst ", "retrain", "retrain epochs=", "model revert", "set mc="})
    EXPECT_NE(std::find(c.begin(), c.end(), want), c.end()) << want;
  const auto items = command_help_items();
  EXPECT_NE(std::find(items.begin(), items.end(), ":set flag=var>p95 (err>0.5, kl>1.5)"), items.end());
}
