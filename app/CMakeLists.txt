# app: the gazedrop executable: main, the CLI subcommands, the TUI's event loop. Everything but
# main() is a library so that the tests can drive commands and the TUI controller directly.
# One source per line keeps merges of new commands trivial.
add_library(gazedrop_app STATIC
  cli_support.cpp
  command_table.cpp
  sample_data.cpp
  command_info.cpp
  command_import.cpp
  command_align.cpp
  command_gaze.cpp
  command_gaze_compare.cpp
  command_gaze_eval.cpp
  command_gaze_train.cpp
  command_gaze_estimate.cpp
  command_review.cpp
  command_train.cpp
  command_eval.cpp
  command_export.cpp
  interrupt.cpp
  processes.cpp
  command_sim.cpp
  command_drive.cpp
  model_policy.cpp
  episode_recorder.cpp
  command_report.cpp
  report/report_plan.cpp
  report/report_eval.cpp
  report/report_closed_loop.cpp
  report/report_dagger.cpp
  report/report_runner.cpp
  report/report_writer.cpp
  tui/review_session.cpp
  tui/controller.cpp
  tui/controller_commands.cpp
  tui/controller_jobs.cpp
  tui/prediction_state.cpp
  tui/retrain_flow.cpp
  tui/config.cpp
  tui/flags.cpp
  tui/retrain_job.cpp
  tui/export_task.cpp
  tui/prediction_worker.cpp
  tui/terminal.cpp
  tui/review_main.cpp
)
target_include_directories(gazedrop_app PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(gazedrop_app PRIVATE ${CURSES_INCLUDE_DIRS})
target_compile_definitions(gazedrop_app PRIVATE NCURSES_WIDECHAR=1)
target_link_libraries(gazedrop_app PUBLIC gazedrop_core gazedrop_views CLI11::CLI11 ${CURSES_LIBRARIES} PRIVATE gazedrop_flags)
gd_use_pch(gazedrop_app)
if(GAZEDROP_MPI)
  target_compile_definitions(gazedrop_app PRIVATE GAZEDROP_WITH_MPI)
  target_link_libraries(gazedrop_app PRIVATE MPI::MPI_CXX)
endif()

add_executable(gazedrop main.cpp)
target_link_libraries(gazedrop PRIVATE gazedrop_app gazedrop_flags)
gd_use_pch(gazedrop)

# The files that define options include CLI11, whose header alone costs seconds of compile time:
# they are compiled as two unity sources (two, so that a 2-core build runs them side by side).
set_target_properties(gazedrop_app PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
set_source_files_properties(command_table.cpp command_info.cpp command_import.cpp command_gaze.cpp
                            command_gaze_compare.cpp command_gaze_eval.cpp command_gaze_train.cpp
                            command_gaze_estimate.cpp PROPERTIES UNITY_GROUP commands_a)
set_source_files_properties(command_review.cpp command_train.cpp command_eval.cpp command_export.cpp
                            command_sim.cpp command_drive.cpp command_report.cpp PROPERTIES UNITY_GROUP commands_b)
