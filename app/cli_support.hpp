// Shared pieces of the headless commands: exit codes, problem printing and progress on stderr
// (only when stderr is a terminal). The command table, which needs CLI11, is app/command_table.hpp:
// CLI11 costs seconds of compile time in every file that includes it.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/drive/drive.hpp"
#include "core/util/problem.hpp"

namespace gd::app {

enum ExitCode { exit_ok = 0, exit_failed = 1, exit_usage = 2 };

int run_info(const std::string& path, bool json, bool deep);

// Runs a command body, turning library errors into messages on stderr and exit code 1. With
// `json`, a refusal also goes to stdout, as {"ok": false, "problems": [...]}, so that a script
// reading the JSON learns why.
int guarded(const std::function<int()>& body, bool json = false);
void print_problems(const Problems& problems);
// The problems as a JSON array of {severity, file, line, field, message}.
nlohmann::json problems_json(const Problems& p);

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
