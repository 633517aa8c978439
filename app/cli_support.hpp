// Shared pieces of the headless commands: the command table, exit codes, problem printing,
// and progress on stderr (only when stderr is a terminal).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/drive/drive.hpp"
#include "core/util/problem.hpp"

namespace gd::app {

enum ExitCode { exit_ok = 0, exit_failed = 1, exit_usage = 2 };

// Subcommands register here; main runs the one that was parsed.
class CommandTable {
 public:
  // Registers a subcommand; every one takes --quiet (no progress lines on stderr).
  void add(CLI::App* sub, std::function<int()> run);
  // Runs the parsed subcommand (nested ones first); returns -1 when none was given.
  int run_parsed() const;

 private:
  struct Entry { CLI::App* sub; std::function<int()> run; };
  std::vector<Entry> entries_;
};

void add_info_command(CLI::App& app, CommandTable& table);
void add_gaze_command(CLI::App& app, CommandTable& table);  // app/command_gaze.cpp
void add_review_command(CLI::App& app, CommandTable& table);
void add_import_command(CLI::App& app, CommandTable& table);
void add_sim_command(CLI::App& app, CommandTable& table);
void add_train_command(CLI::App& app, CommandTable& table);
void add_eval_command(CLI::App& app, CommandTable& table);
void add_export_command(CLI::App& app, CommandTable& table);
void add_drive_command(CLI::App& app, CommandTable& table);  // app/command_drive.cpp
void add_report_command(CLI::App& app, CommandTable& table);  // app/command_report.cpp
int run_info(const std::string& path, bool json, bool deep);

// The parsed command line of `sub` as "gazedrop NAME --opt value ...", for the provenance a command
// records (a recorded drive's source, a report's header); options named in `leave_out` are left out.
std::string command_line_of(const CLI::App& sub, const std::vector<std::string>& leave_out = {});

// Runs a command body, turning library errors into messages on stderr and exit code 1.
int guarded(const std::function<int()>& body);
void print_problems(const Problems& problems);

// Progress on stderr: a bar redrawn in place on a terminal; elsewhere (a log file, a pipe) one
// plain line every few seconds, so that a long command run from a script shows it is alive.
// --quiet turns both off.
class Progress {
 public:
  static void set_quiet(bool quiet);
  static bool quiet();
  explicit Progress(std::string label, long total);
  ~Progress();
  void update(long done, const std::string& note = "");
  void set_total(long total) { total_ = total; }
  void finish();

 private:
  std::string label_;
  long total_;
  bool tty_, finished_ = false;
  double start_;
  double last_draw_ = -1;
  std::string eta(double frac, double elapsed) const;
};

}  // namespace gd::app
