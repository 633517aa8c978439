// The subcommand table: each command registers its CLI11 options and its body here, and main runs
// the one that was parsed. Only the files that define options include this header (and CLI11).
#pragma once
#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "app/cli_support.hpp"

namespace gd::app {

// Subcommands register here; main runs the one that was parsed.
class CommandTable {
 public:
  // Registers a subcommand; every one takes --quiet (no progress lines on stderr).
  void add(CLI::App* sub, std::function<int()> run);
  // Runs the parsed subcommand (nested ones first); returns -1 when none was given.
  int run_parsed() const;

 private:
  struct Entry {
    CLI::App* sub;
    std::function<int()> run;
  };
  std::vector<Entry> entries_;
};

void add_info_command(CLI::App& app, CommandTable& table);
void add_gaze_command(CLI::App& app, CommandTable& table);  // app/command_gaze.cpp
void add_review_command(CLI::App& app, CommandTable& table);
void add_import_command(CLI::App& app, CommandTable& table);
void add_align_command(CLI::App& app, CommandTable& table);  // app/command_align.cpp
void add_sim_command(CLI::App& app, CommandTable& table);
void add_train_command(CLI::App& app, CommandTable& table);
void add_eval_command(CLI::App& app, CommandTable& table);
void add_export_command(CLI::App& app, CommandTable& table);
void add_drive_command(CLI::App& app, CommandTable& table);   // app/command_drive.cpp
void add_report_command(CLI::App& app, CommandTable& table);  // app/command_report.cpp

// For a seed or another unsigned option: CLI11 would wrap "-1" to 18446744073709551615.
inline const CLI::Validator kNotNegative(
    [](std::string& s) {
      return s.find('-') == std::string::npos ? std::string() : "expected a number >= 0, found " + s;
    },
    "UINT");
// For a float option: CLI11 reads "nan" and "inf" as numbers.
inline const CLI::Validator kFinite(
    [](std::string& s) {
      try {
        if (std::isfinite(std::stod(s))) return std::string();
      } catch (const std::exception&) {
      }
      return "expected a finite number, found " + s;
    },
    "FINITE");

// The parsed command line of `sub` as "gazedrop NAME --opt value ...", for the provenance a command
// records (a recorded drive's source, a report's header); options named in `leave_out` are left out.
std::string command_line_of(const CLI::App& sub, const std::vector<std::string>& leave_out = {});

}  // namespace gd::app
