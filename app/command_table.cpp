#include "app/command_table.hpp"

#include <algorithm>

namespace gd::app {

void CommandTable::add(CLI::App* sub, std::function<int()> run) {
  sub->add_flag("--quiet")->description("No progress lines on stderr");
  entries_.push_back({sub, std::move(run)});
}

std::string command_line_of(const CLI::App& sub, const std::vector<std::string>& leave_out) {
  std::string line = "gazedrop";
  for (const CLI::App* p = &sub; p && p->get_parent(); p = p->get_parent()) line.insert(8, " " + p->get_name());
  for (const auto* opt : sub.get_options()) {
    const std::string& name = opt->get_name();
    if (opt->count() == 0 || name == "--help" || std::find(leave_out.begin(), leave_out.end(), name) != leave_out.end())
      continue;
    for (const auto& v : opt->results()) line += " " + name + (opt->get_expected_min() > 0 ? " " + v : "");
  }
  return line;
}

int CommandTable::run_parsed() const {
  // Deepest parsed subcommand first, so that `gaze compare` runs compare, not gaze.
  const Entry* best = nullptr;
  int best_depth = -1;
  for (const auto& e : entries_) {
    if (!e.sub->parsed()) continue;
    int depth = 0;
    for (const CLI::App* p = e.sub->get_parent(); p; p = p->get_parent()) ++depth;
    if (depth > best_depth) {
      best = &e;
      best_depth = depth;
    }
  }
  if (!best) return -1;
  Progress::set_quiet(best->sub->count("--quiet") > 0);
  return best->run();
}

}  // namespace gd::app
