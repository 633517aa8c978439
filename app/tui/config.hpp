// The review TUI's settings file: $XDG_CONFIG_HOME/gazedrop/config.json (else ~/.config/gazedrop/
// config.json), all keys optional:
//   {"keys": {"delete_segment": ["d"], "step_forward": ["l", "Right"]},  // action -> keys (replaces its defaults)
//    "flag": "var>p95", "mc_passes": 50, "export_dir": "gazedrop-export", "colors": true,
//    "retrain_mpi": "mpirun -np 4 --hostfile hosts"}  // :retrain's launcher, words split at spaces
// Problems (bad JSON, unknown actions or keys, a key given to two actions) are reported at start and
// the defaults are kept for what is wrong; NO_COLOR in the environment turns colours off too.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "views/actions.hpp"

namespace gd::app {

struct TuiConfig {
  ui::Keymap keymap = ui::Keymap::defaults();
  std::string flag_rule = "var>p95";
  int mc_passes = 50;
  std::string export_dir = "gazedrop-export";
  bool colors = true;
  std::vector<std::string> retrain_mpi;  // empty: :retrain runs gazedrop train itself
  std::filesystem::path path;            // where it was read from ("" = none)
  std::vector<std::string> problems;     // to show at start
};

std::filesystem::path tui_config_path();
TuiConfig load_tui_config(const std::filesystem::path& path);

}  // namespace gd::app
