// The `gaze` command group: each subcommand lives in its own app/command_gaze_<name>.cpp and registers
// on the group from add_gaze_command() (command_gaze.cpp). Adding one (`gaze train`, `gaze estimate`) is
// a declaration here, one line there, and the file in app/CMakeLists.txt.
#pragma once
#include <optional>
#include <string>

#include "app/command_table.hpp"

namespace gd::app {

void add_gaze_compare_command(CLI::App& gaze, CommandTable& table);
void add_gaze_eval_command(CLI::App& gaze, CommandTable& table);
void add_gaze_train_command(CLI::App& gaze, CommandTable& table);
void add_gaze_estimate_command(CLI::App& gaze, CommandTable& table);

// "128x64" -> {128, 64}; for options such as --size. Empty optional when malformed or out of 1..limit.
struct MapSize {
  int width = 0, height = 0;
};
std::optional<MapSize> parse_map_size(const std::string& text, int limit = 4096);

}  // namespace gd::app
