#include "app/tui/flags.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/util/csv.hpp"
#include "core/util/format.hpp"

namespace gd::app {

const char* metric_name(FlagMetric m) {
  switch (m) {
    case FlagMetric::var:
      return "var";
    case FlagMetric::err:
      return "err";
    case FlagMetric::kl:
      return "kl";
    case FlagMetric::diff:
      return "diff";
  }
  return "?";
}

std::optional<FlagMetric> metric_from_name(const std::string& name) {
  for (FlagMetric m : {FlagMetric::var, FlagMetric::err, FlagMetric::kl, FlagMetric::diff})
    if (name == metric_name(m)) return m;
  return std::nullopt;
}

std::optional<std::vector<FlagRule>> parse_flag_rules(const std::string& spec, std::string* error) {
  std::vector<FlagRule> rules;
  std::stringstream ss(spec);
  for (std::string part; std::getline(ss, part, ',');) {
    std::string p(trim(part));
    auto gt = p.find('>');
    std::string name = p.substr(0, gt), value = gt == std::string::npos ? "" : p.substr(gt + 1);
    FlagRule r;
    if (auto m = metric_from_name(name)) {
      r.metric = *m;
    } else {
      if (error) *error = "expected var, err, kl or diff before '>', found '" + name + "'";
      return std::nullopt;
    }
    if (!value.empty() && value[0] == 'p') {
      r.percentile = true;
      value = value.substr(1);
    }
    auto v = parse_double(value);
    if (!v || !std::isfinite(*v) || *v < 0 || (r.percentile && *v > 100)) {
      if (error)
        *error = "expected a threshold >= 0 (or a percentile p0..p100) after '" + name + ">', found '" + value + "'";
      return std::nullopt;
    }
    r.threshold = *v;
    rules.push_back(r);
  }
  if (rules.empty()) {
    if (error) *error = "expected a rule such as var>p95, err>0.5 or kl>1.5";
    return std::nullopt;
  }
  return rules;
}

std::string describe(const std::vector<FlagRule>& rules) {
  std::string s;
  for (const auto& r : rules)
    s += (s.empty() ? "" : ",") + std::string(metric_name(r.metric)) + ">" + (r.percentile ? "p" : "") +
         shortest(r.threshold);
  return s;
}

float flag_value(const ui::DriveState& d, long f, FlagMetric m) {
  const ui::FrameResult& r = d.results[static_cast<std::size_t>(f)];
  switch (m) {
    case FlagMetric::var:
      return r.mc_var;
    case FlagMetric::kl:
      return r.kl_est;
    case FlagMetric::err:
      return std::isnan(r.predicted) ? NAN : std::abs(r.predicted - d.steering[static_cast<std::size_t>(f)]);
    case FlagMetric::diff:
      return std::abs(r.diff());
  }
  return NAN;
}

std::vector<FlagRule> resolve(const std::vector<FlagRule>& rules, const ui::DriveState& d) {
  std::vector<FlagRule> out = rules;
  for (auto& r : out) {
    if (!r.percentile) continue;
    std::vector<float> v;
    for (long f = 0; f < d.frames; ++f)
      if (float x = flag_value(d, f, r.metric); !std::isnan(x)) v.push_back(x);
    r.percentile = false;
    if (v.empty()) {
      r.threshold = INFINITY;
      continue;
    }
    std::size_t k = std::min(v.size() - 1,
                             static_cast<std::size_t>(std::floor(r.threshold / 100.0 * static_cast<double>(v.size()))));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    r.threshold = v[k];
  }
  return out;
}

bool flagged(const ui::DriveState& d, long f, const std::vector<FlagRule>& resolved) {
  for (const auto& r : resolved)
    if (float x = flag_value(d, f, r.metric); !std::isnan(x) && x > r.threshold) return true;
  return false;
}

std::vector<long> flagged_frames(const ui::DriveState& d, const std::vector<FlagRule>& rules) {
  const std::vector<FlagRule> r = resolve(rules, d);
  std::vector<long> hits;
  for (long f = 0; f < d.frames; ++f)
    if (flagged(d, f, r)) hits.push_back(f);
  return hits;
}

std::optional<long> next_flagged(const ui::DriveState& d, long from, int direction,
                                 const std::vector<FlagRule>& rules) {
  return nth_flagged(d, from, direction, 1, rules);
}

std::optional<long> nth_flagged(const ui::DriveState& d, long from, int direction, long n,
                                const std::vector<FlagRule>& rules) {
  if (d.frames <= 0 || n < 1) return std::nullopt;
  const std::vector<long> hits = flagged_frames(d, rules);
  if (hits.empty()) return std::nullopt;
  const long m = static_cast<long>(hits.size());
  // The first hit after `from` in the direction (wrapping), then n - 1 hits further on.
  long first;
  if (direction > 0) {
    first = static_cast<long>(std::upper_bound(hits.begin(), hits.end(), from) - hits.begin()) % m;
  } else {
    const long below = static_cast<long>(std::lower_bound(hits.begin(), hits.end(), from) - hits.begin());
    first = below == 0 ? m - 1 : below - 1;
  }
  const long steps = (n - 1) % m;
  const long i = direction > 0 ? (first + steps) % m : ((first - steps) % m + m) % m;
  return hits[static_cast<std::size_t>(i)];
}

std::vector<long> worst_frames(const ui::DriveState& d, std::size_t n, FlagMetric m) {
  std::vector<long> frames;
  for (long f = 0; f < d.frames; ++f)
    if (!std::isnan(flag_value(d, f, m))) frames.push_back(f);
  std::sort(frames.begin(), frames.end(), [&](long a, long b) {
    float va = flag_value(d, a, m), vb = flag_value(d, b, m);
    return va != vb ? va > vb : a < b;
  });
  if (frames.size() > n) frames.resize(n);
  return frames;
}

}  // namespace gd::app
