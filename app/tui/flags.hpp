// Flagged frames: where a reviewer should look. A rule names a per-frame value (MC variance, KL of
// the estimated gaze, the |human - predicted| steering error, or |A - B| of two compared models'
// predictions) and a threshold, absolute
// ("var>0.01") or a percentile of the drive's known values ("var>p95"); several rules joined by
// commas flag a frame when any holds. f/F jump to the next/previous flagged frame; :worst N lists
// the worst frames by one of them.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "views/app_state.hpp"

namespace gd::app {

enum class FlagMetric { var, err, kl, diff };
const char* metric_name(FlagMetric m);
std::optional<FlagMetric> metric_from_name(const std::string& name);

struct FlagRule {
  FlagMetric metric = FlagMetric::var;
  double threshold = 0;
  bool percentile = false;  // threshold is a percentile (0..100) of the drive's known values
};

// "var>4", "err>5", "kl>1.5", "diff>p95", "var>p95,err>0.5"; nullopt (with `error`) when malformed.
std::optional<std::vector<FlagRule>> parse_flag_rules(const std::string& spec, std::string* error = nullptr);
std::string describe(const std::vector<FlagRule>& rules);

// The value of a metric for a frame (NaN when unknown).
float flag_value(const ui::DriveState& d, long frame, FlagMetric m);
// Resolves percentiles over the drive's known values into absolute thresholds.
std::vector<FlagRule> resolve(const std::vector<FlagRule>& rules, const ui::DriveState& d);
bool flagged(const ui::DriveState& d, long frame, const std::vector<FlagRule>& resolved);
// Every flagged frame, in order.
std::vector<long> flagged_frames(const ui::DriveState& d, const std::vector<FlagRule>& rules);
// The next (direction +1) or previous (-1) flagged frame after `from`, wrapping around; nullopt when none.
std::optional<long> next_flagged(const ui::DriveState& d, long from, int direction, const std::vector<FlagRule>& rules);
// The n-th (n >= 1) such frame: `3f` is the third flagged frame after the cursor, wrapping around
// as often as n needs.
std::optional<long> nth_flagged(const ui::DriveState& d, long from, int direction, long n,
                                const std::vector<FlagRule>& rules);
// The N frames with the highest value of `m` (known values only), highest first, ties by frame.
std::vector<long> worst_frames(const ui::DriveState& d, std::size_t n, FlagMetric m = FlagMetric::var);

}  // namespace gd::app
