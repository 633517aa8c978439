// `gazedrop gaze compare REAL.png EST.png [--points CSV] [--json]`: the five saliency metrics of an
// estimated gaze map against a real one (core/gaze/saliency_metrics.hpp). Read-only.
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/command_gaze.hpp"
#include "core/gaze/saliency_io.hpp"
#include "core/gaze/saliency_metrics.hpp"
#include "core/util/format.hpp"

namespace gd::app {

namespace {

struct CompareOptions {
  std::string real, estimated, points;
  bool json = false;
};

int run_compare(const CompareOptions& o) {
  // Read everything first, so that every input problem is reported before any result.
  cv::Mat real = read_saliency_map_image(o.real);
  cv::Mat estimated = read_saliency_map_image(o.estimated);
  std::optional<FixationMap> fixations;
  if (!o.points.empty()) fixations = fixation_map(read_fixation_points_csv(o.points), real.cols, real.rows);

  SaliencyScores s = saliency_scores(real, estimated, fixations ? &*fixations : nullptr, "real map (" + o.real + ")",
                                     "estimated map (" + o.estimated + ")");
  const std::pair<const char*, const MetricResult*> metrics[] = {
      {"kl", &s.kl}, {"cc", &s.cc}, {"nss", &s.nss}, {"sim", &s.sim}, {"auc_judd", &s.auc_judd}};

  nlohmann::ordered_json warnings = nlohmann::ordered_json::array();
  for (const auto& [name, r] : metrics)
    for (const auto& w : r->warnings) {
      if (w.issue == SaliencyIssue::no_fixations) continue;  // the 'n/a' says it
      std::cerr << "gazedrop gaze compare: warning: " << name << ": " << w.message << "\n";
      warnings.push_back({{"metric", name}, {"issue", to_string(w.issue)}, {"message", w.message}});
    }
  if (o.json) {
    nlohmann::ordered_json j;
    j["real"] = o.real;
    j["estimated"] = o.estimated;
    j["size"] = {{"width", real.cols}, {"height", real.rows}};
    j["estimated_size"] = {{"width", estimated.cols}, {"height", estimated.rows}};
    j["points"] = fixations ? nlohmann::ordered_json(fixations->points) : nlohmann::ordered_json(nullptr);
    j["fixated_pixels"] = s.fixated_pixels;
    for (const auto& [name, r] : metrics)
      j[name] = r->value ? nlohmann::ordered_json(*r->value) : nlohmann::ordered_json(nullptr);
    j["warnings"] = warnings;
    std::cout << j.dump(2) << "\n";
  } else {
    for (const auto& [name, r] : metrics) {
      std::string v = r->value ? fixed(*r->value, 6) : "n/a";
      if (v == "-0.000000") v.erase(0, 1);  // KL of identical maps is -N*eps
      std::cout << name << " " << v << "\n";
    }
  }
  return exit_ok;
}

}  // namespace

void add_gaze_compare_command(CLI::App& gaze, CommandTable& table) {
  auto opts = std::make_shared<CompareOptions>();
  CLI::App* sub = gaze.add_subcommand(
      "compare", "Saliency metrics (KL, CC, NSS, SIM, AUC-Judd) of an estimated gaze map against a real one");
  sub->add_option("REAL", opts->real, "The real gaze map: an 8- or 16-bit PNG, gray or colour (read as gray)")
      ->required();
  sub->add_option("EST", opts->estimated, "The estimated gaze map, resized bilinearly to REAL's size")->required();
  sub->add_option("--points", opts->points,
                  "CSV of fixation points x,y (normalised to [0,1], origin top-left), with or without a header "
                  "naming x and y (then a valid column, if any, filters rows); needed for NSS and AUC-Judd");
  sub->add_flag("--json", opts->json, "Print one JSON object instead of text");
  sub->footer(
      "Prints one 'name value' line per metric: kl, cc, nss, sim, auc_judd ('n/a' for NSS and AUC-Judd without "
      "--points). Definitions: the MIT saliency benchmark (Bylinskii et al.), in double precision, eps = 2.2204e-16; "
      "AUC-Judd without random jitter. Warnings (a constant map, ...) go to stderr.\n"
      "Exit status: 0 = ok (warnings allowed), 1 = unreadable or bad input, 2 = usage error.");
  table.add(sub, [opts] { return guarded([&] { return run_compare(*opts); }); });
}

}  // namespace gd::app
