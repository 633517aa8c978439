// Writes OUT/report.md and its PNG charts from the results of `gazedrop report`
// (report_runner.hpp): every figure over the seeds with mean, sd and range, the same-seed paired
// differences, the paper's numbers beside them, and claim by claim whether each holds here.
#pragma once
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "app/report/report_plan.hpp"

namespace gd::app {

struct ReportContext {
  std::string build;  // the source revision and build type
  std::string date;   // when the report was written, UTC
};

// Returns the path of report.md.
std::filesystem::path write_report(const std::filesystem::path& out, const nlohmann::json& results,
                                   const ReportPlan& plan, const ReportContext& context);

// The verdict on a claim that the paired changes (percent, per seed) are negative (`expect_negative`)
// or positive: "holds on every seed", "holds on average, not on every seed", "does not hold", or
// "not measured".
std::string verdict(const std::vector<double>& changes, bool expect_negative);

}  // namespace gd::app
