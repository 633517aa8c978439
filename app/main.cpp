// gazedrop: the command line. Subcommands register in a table; with no subcommand the review TUI
// opens on sample_data/.
#include <unistd.h>

#include <filesystem>
#include <iostream>

#include "app/command_table.hpp"
#include "app/sample_data.hpp"
#include "app/tui/review_main.hpp"

int main(int argc, char** argv) {
  using namespace gd::app;
  CLI::App app{
      "gazedrop: review and annotate drives with the driver's gaze; train and run the\n"
      "gaze-modulated-dropout imitation model (Chen et al., IROS 2019)."};
  app.require_subcommand(0, 1);
  app.fallthrough(false);
  CommandTable table;
  add_info_command(app, table);
  add_gaze_command(app, table);
  add_review_command(app, table);
  add_import_command(app, table);
  add_align_command(app, table);
  add_sim_command(app, table);
  add_train_command(app, table);
  add_eval_command(app, table);
  add_export_command(app, table);
  add_drive_command(app, table);
  add_report_command(app, table);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e) == 0 ? exit_ok : exit_usage;
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e) == 0 ? exit_ok : exit_usage;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return exit_usage;
  }
  int rc = table.run_parsed();
  if (rc >= 0) return rc;
  // No subcommand: the review TUI on the sample data.
  auto sample = find_sample_data(argv[0]);
  if (!sample) {
    std::cerr << "gazedrop: no sample_data/ found (looked in the working directory, beside the executable and in "
              << GAZEDROP_SOURCE_DIR << "); give a path: gazedrop review PATH\n";
    return exit_failed;
  }
  return run_review({*sample});
}
