// The `:` commands once: what is typed, its arguments and its help. The controller dispatches on
// this table, Tab completes from it and the help screen's command section is generated from it, as
// the action table does for keys (docs/review-tui.md lists the same, which a test checks).
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace gd::ui {

// Whether a command takes arguments after a space: none, optional (`:worst` alone means 20, and
// an argument in brackets is completed up to its '=': `:retrain epochs=`), or required.
enum class CommandArgs { none, optional, required };

// A(id, typed name ("" for a bare frame number), alias, args kind, args as the help shows them, help)
#define GAZEDROP_COMMANDS(C)                                                             \
  C(save, "w", "", none, "", "save")                                                     \
  C(quit, "q", "", none, "", "quit")                                                     \
  C(save_quit, "wq", "x", none, "", "")                                                  \
  C(force_quit, "q!", "", none, "", "quit without saving (edits stay in the journal)")   \
  C(go_to_frame, "", "", required, "123", "go to frame 123")                             \
  C(go_to_time, "t", "", required, "12.5", "go to 12.5 s")                               \
  C(worst, "worst", "", optional, "[N] [var|err|diff]", "the N worst frames")            \
  C(split, "split", "", none, "", "split the segment at the cursor")                     \
  C(set, "set", "", required, "NAME=VALUE", "")                                          \
  C(retrain, "retrain", "", optional, "[epochs=N]", "")                                  \
  C(cancel, "cancel", "", optional, "[JOB]", "stop mc, export or retrain (all: no JOB)") \
  C(compare, "compare", "", required, "MODEL|off", "model B beside A")                   \
  C(model_accept, "model accept", "", none, "", "")                                      \
  C(model_reject, "model reject", "", none, "", "")                                      \
  C(model_revert, "model revert", "", none, "", "")                                      \
  C(help, "help", "h", none, "", "this help")

enum class Command {
#define GD_COMMAND_ENUM(id, name, alias, kind, args, help) id,
  GAZEDROP_COMMANDS(GD_COMMAND_ENUM)
#undef GD_COMMAND_ENUM
};

struct CommandInfo {
  Command command;
  const char* name;
  const char* alias;  // "" when none
  CommandArgs kind;
  const char* args;
  const char* help;  // "" when the name says it
};
const std::vector<CommandInfo>& command_table();

// The settings of `:set NAME=VALUE`: S(id, name, value as the messages show it, example for the help
// screen ("" shows the value)).
#define GAZEDROP_SETTINGS(S)                           \
  S(export_dir, "export_dir", "DIR", "")               \
  S(flag, "flag", "RULE", "var>p95 (err>0.5, kl>1.5)") \
  S(mc, "mc", "T", "")

enum class Setting {
#define GD_SETTING_ENUM(id, name, value, example) id,
  GAZEDROP_SETTINGS(GD_SETTING_ENUM)
#undef GD_SETTING_ENUM
};

struct SettingInfo {
  Setting setting;
  const char* name;
  const char* value;
  const char* example;
};
const std::vector<SettingInfo>& setting_table();
std::optional<Setting> setting_from_name(const std::string& name);

// How the help and docs/review-tui.md write a command: ":worst N", ":retrain [epochs=N]", ":123";
// and a setting: ":set mc=T".
std::string command_usage(const CommandInfo& c);
std::string setting_usage(const SettingInfo& s);

struct ParsedCommand {
  Command command;
  std::string args;  // the text after the name and one space, as typed; the whole line for a frame number
};
// The command a (trimmed, non-empty) line names, or nullopt.
std::optional<ParsedCommand> parse_command(const std::string& line);
// What Tab completes to, in table order: names, names with the space before a required or optional
// argument, `retrain epochs=`, and `set NAME=` for every setting.
std::vector<std::string> command_completions();
// The jobs `:cancel JOB` stops: "mc" (the MC worker), "export", "retrain". Tab completes them.
const std::vector<std::string>& job_names();
// The help screen's items (":w save", ":set mc=T", ...), in table order; the help command itself is
// left out (its screen is open when they are read).
std::vector<std::string> command_help_items();

}  // namespace gd::ui
