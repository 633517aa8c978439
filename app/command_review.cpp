// `gazedrop review PATH...`: open drives and datasets in the review TUI.
#include "app/command_table.hpp"
#include "app/tui/review_main.hpp"

namespace gd::app {

void add_review_command(CLI::App& app, CommandTable& table) {
  auto paths = std::make_shared<std::vector<std::string>>();
  auto compare = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("review",
                                     "Open drives or datasets in the review TUI (step, see gaze and "
                                     "uncertainty, mark overtakes, export)");
  sub->add_option("PATH", *paths, "Drive folders or dataset folders")->required();
  sub->add_option("--compare", *compare,
                  "A second driving model (B), run beside the dataset's model (A) on the same frames: both "
                  "predictions, their difference and both MC variances")
      ->check(CLI::ExistingFile);
  sub->footer("Press ? inside for the keys. Edits are journaled at once; :w saves.");
  table.add(sub, [paths, compare] {
    std::vector<std::filesystem::path> p(paths->begin(), paths->end());
    return run_review(p, compare->empty() ? std::nullopt : std::optional<std::filesystem::path>(*compare));
  });
}

}  // namespace gd::app
