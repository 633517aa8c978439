// `gazedrop gaze ...`: the group that holds the gaze-map commands (compare, eval, and the gaze network's
// train and estimate).
#include "app/command_gaze.hpp"

#include "core/util/csv.hpp"

namespace gd::app {

std::optional<MapSize> parse_map_size(const std::string& text, int limit) {
  const auto x = text.find('x');
  if (x == std::string::npos) return std::nullopt;
  auto w = parse_int(std::string_view(text).substr(0, x));
  auto h = parse_int(std::string_view(text).substr(x + 1));
  if (!w || !h || *w < 1 || *h < 1 || *w > limit || *h > limit) return std::nullopt;
  return MapSize{static_cast<int>(*w), static_cast<int>(*h)};
}

void add_gaze_command(CLI::App& app, CommandTable& table) {
  CLI::App* gaze =
      app.add_subcommand("gaze",
                         "Gaze maps: compare an estimated map with a real one; evaluate the gaze maps of a dataset; "
                         "train the gaze network and cache its estimated maps");
  gaze->require_subcommand(1);
  add_gaze_compare_command(*gaze, table);
  add_gaze_eval_command(*gaze, table);
  add_gaze_train_command(*gaze, table);
  add_gaze_estimate_command(*gaze, table);
}

}  // namespace gd::app
