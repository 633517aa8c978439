#include "app/tui/config.hpp"

#include <cstdlib>
#include <map>
#include <sstream>

#include "app/tui/flags.hpp"
#include "core/util/json_file.hpp"

namespace gd::app {

namespace fs = std::filesystem;

fs::path tui_config_path() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  if (xdg && *xdg) return fs::path(xdg) / "gazedrop" / "config.json";
  const char* home = std::getenv("HOME");
  return home ? fs::path(home) / ".config" / "gazedrop" / "config.json" : fs::path();
}

TuiConfig load_tui_config(const fs::path& path) {
  TuiConfig c;
  std::error_code ec;
  if (path.empty() || !fs::exists(path, ec)) return c;
  c.path = path;
  Problems problems;
  JsonFile f = JsonFile::read(path, problems);
  auto report = [&] {
    for (const auto& line : problems.lines()) c.problems.push_back(line);
  };
  if (!f.ok()) {
    report();
    return c;
  }
  const auto& j = f.json();
  if (j.contains("keys")) {
    if (!j["keys"].is_object()) {
      problems.error(f.path(), f.line_of("keys"), "keys",
                     "expected an object of action: [keys], found " + json_type_name(j["keys"]));
    } else {
      std::map<int, std::string> given;  // key -> action, to find a key given to two actions
      for (auto it = j["keys"].begin(); it != j["keys"].end(); ++it) {
        auto action = ui::action_from_name(it.key());
        std::string field = "keys." + it.key();
        if (!action) {
          problems.error(f.path(), f.line_of(it.key()), field,
                         "expected an action name (as in the help), found '" + it.key() + "'");
          continue;
        }
        std::vector<int> keys;
        for (const auto& k : it.value().is_array() ? it.value() : nlohmann::json::array({it.value()})) {
          auto code = k.is_string() ? ui::key_from_name(k.get<std::string>()) : std::nullopt;
          if (!code) {
            problems.error(f.path(), f.line_of(it.key()), field,
                           "expected key names such as \"x\", \"Ctrl-r\", \"Left\", \"PgUp\", found " + k.dump());
            continue;
          }
          if (auto other = given.find(*code); other != given.end())
            problems.error(f.path(), f.line_of(it.key()), field,
                           "key " + ui::key_name(*code) + " is given to both " + other->second + " and " + it.key() +
                               "; " + it.key() + " keeps it");
          given[*code] = it.key();
          keys.push_back(*code);
        }
        if (keys.empty()) continue;
        for (int k : c.keymap.keys_for(*action)) c.keymap.unbind(k);
        for (int k : keys) {
          auto before = c.keymap.bind(k, *action);
          if (before && *before != *action && !given.count(k))
            problems.warning(f.path(), f.line_of(it.key()), field,
                             "key " + ui::key_name(k) + " no longer does " + ui::action_name(*before));
          else if (before && *before != *action)
            problems.warning(
                f.path(), f.line_of(it.key()), field,
                "key " + ui::key_name(k) + " now does " + it.key() + " instead of " + ui::action_name(*before));
        }
      }
    }
  }
  std::string flag = f.string_field("flag", false, c.flag_rule);
  std::string why;
  if (parse_flag_rules(flag, &why))
    c.flag_rule = flag;
  else
    problems.error(f.path(), f.line_of("flag"), "flag", why);
  c.mc_passes = static_cast<int>(f.integer_field("mc_passes", false, 1, 1000, c.mc_passes));
  c.export_dir = f.string_field("export_dir", false, c.export_dir);
  {
    std::istringstream words(f.string_field("retrain_mpi", false, ""));
    for (std::string w; words >> w;) c.retrain_mpi.push_back(w);
  }
  if (j.contains("colors")) {
    if (j["colors"].is_boolean())
      c.colors = j["colors"].get<bool>();
    else
      problems.error(f.path(), f.line_of("colors"), "colors", "expected true or false, found " + j["colors"].dump());
  }
  report();
  return c;
}

}  // namespace gd::app
