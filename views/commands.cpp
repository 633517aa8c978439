#include "views/commands.hpp"

#include "core/util/csv.hpp"

namespace gd::ui {

const std::vector<CommandInfo>& command_table() {
  static const std::vector<CommandInfo> table = {
#define GD_COMMAND_INFO(id, name, alias, kind, args, help) {Command::id, name, alias, CommandArgs::kind, args, help},
      GAZEDROP_COMMANDS(GD_COMMAND_INFO)
#undef GD_COMMAND_INFO
  };
  return table;
}

const std::vector<SettingInfo>& setting_table() {
  static const std::vector<SettingInfo> table = {
#define GD_SETTING_INFO(id, name, value, example) {Setting::id, name, value, example},
      GAZEDROP_SETTINGS(GD_SETTING_INFO)
#undef GD_SETTING_INFO
  };
  return table;
}

std::optional<Setting> setting_from_name(const std::string& name) {
  for (const auto& s : setting_table())
    if (name == s.name) return s.setting;
  return std::nullopt;
}

std::string command_usage(const CommandInfo& c) {
  std::string u = std::string(":") + c.name;
  if (c.kind != CommandArgs::none && c.command != Command::set) u += (u.size() > 1 ? " " : "") + std::string(c.args);
  return u;
}

std::string setting_usage(const SettingInfo& s) { return std::string(":set ") + s.name + "=" + s.value; }

std::optional<ParsedCommand> parse_command(const std::string& line) {
  for (const auto& c : command_table()) {
    const std::string name = c.name;
    if (name.empty()) continue;
    const bool exact = line == name || (*c.alias && line == c.alias);
    if (exact && c.kind != CommandArgs::required) return ParsedCommand{c.command, ""};
    if (c.kind != CommandArgs::none && line.size() > name.size() && line.rfind(name + " ", 0) == 0)
      return ParsedCommand{c.command, line.substr(name.size() + 1)};
  }
  if (parse_int(line)) return ParsedCommand{Command::go_to_frame, line};
  return std::nullopt;
}

std::vector<std::string> command_completions() {
  std::vector<std::string> out;
  for (const auto& c : command_table()) {
    const std::string name = c.name;
    if (name.empty()) continue;
    const std::string args = c.args;
    if (c.command == Command::cancel) {
      out.push_back(name);
      for (const auto& j : job_names()) out.push_back(name + " " + j);
    } else if (c.kind == CommandArgs::none)
      out.push_back(name);
    else if (c.kind == CommandArgs::required)
      out.push_back(name + " ");
    else if (args.size() > 2 && args.front() == '[' && args.find('=') != std::string::npos) {
      out.push_back(name);
      out.push_back(name + " " + args.substr(1, args.find('=')));
    } else {
      out.push_back(name + " ");
    }
  }
  for (const auto& s : setting_table()) out.push_back(std::string("set ") + s.name + "=");
  return out;
}

const std::vector<std::string>& job_names() {
  static const std::vector<std::string> names = {"mc", "export", "retrain"};
  return names;
}

std::vector<std::string> command_help_items() {
  std::vector<std::string> out;
  for (const auto& c : command_table()) {
    if (c.command == Command::help) continue;
    if (c.command == Command::set) {
      for (const auto& s : setting_table())
        out.push_back(std::string(":set ") + s.name + "=" + (*s.example ? s.example : s.value));
      continue;
    }
    std::string item = command_usage(c);
    if (*c.help) item += std::string(" ") + c.help;
    out.push_back(item);
  }
  return out;
}

}  // namespace gd::ui
