// `gazedrop review PATH...`: open drives and datasets in the review TUI.
#include "app/command_table.hpp"
#include "app/tui/review_main.hpp"

namespace gd::app {

void add_review_command(CLI::App& app, CommandTable& table) {
  auto paths = std::make_shared<std::vector<std::string>>();
  CLI::App* sub = app.add_subcommand("review",
                                     "Open drives or datasets in the review TUI (step, see gaze and "
                                     "uncertainty, mark overtakes, export)");
  sub->add_option("PATH", *paths, "Drive folders or dataset folders")->required();
  sub->footer("Press ? inside for the keys. Edits are journaled at once; :w saves.");
  table.add(sub, [paths] {
    std::vector<std::filesystem::path> p(paths->begin(), paths->end());
    return run_review(p);
  });
}

}  // namespace gd::app
