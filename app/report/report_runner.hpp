// Runs the experiments of `gazedrop report` (docs/report.md) and keeps their results in
// OUT/results.json, rewritten atomically after each one: a report that is stopped (Ctrl-C, a
// crash, the machine) resumes where it stopped when run again with the same settings, and the
// markdown can be written again from the file alone.
#pragma once
#include <atomic>
#include <filesystem>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "app/report/report_plan.hpp"

namespace gd::app {

struct ReportInputs {
  std::filesystem::path out;
  std::optional<std::filesystem::path> dataset;     // the user's; none: the plan's simulation in OUT/data
  std::optional<std::filesystem::path> gaze_model;  // the user's; none: trained into OUT/models/gaze.gdm
  ReportPlan plan;
  std::string command_line;
  bool force = false;  // replace results of other settings in OUT
};

using ReportLog = std::function<void(const std::string& line)>;

// Returns the results (also in OUT/results.json). Throws InputError for unusable inputs, and
// stops with results["interrupted"] = true when `cancel` is set.
nlohmann::json run_report(const ReportInputs& in, const ReportLog& log, const std::atomic<bool>* cancel = nullptr);

}  // namespace gd::app
