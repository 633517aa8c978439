find_package(GTest REQUIRED)
include(GoogleTest)

add_library(gazedrop_testsupport STATIC support/temp_dir.cpp)
target_include_directories(gazedrop_testsupport PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gazedrop_testsupport PUBLIC gazedrop_core gazedrop_fixture GTest::gtest PRIVATE gazedrop_flags)
gd_use_test_pch(gazedrop_testsupport)

# A test's time budgets are scaled in the sanitizer build (tests/support/time_scale.hpp), and so is
# ctest's limit per test.
set(gd_test_timeout 300)
if(GAZEDROP_SANITIZE)
  set(gd_test_timeout 1800)
endif()

# gd_test(NAME sources...): one gtest program, each TEST its own ctest entry.
function(gd_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE gazedrop_app gazedrop_core gazedrop_views gazedrop_testsupport GTest::gtest_main gazedrop_flags)
  target_compile_definitions(${name} PRIVATE GAZEDROP_BIN="$<TARGET_FILE:gazedrop>"
                                             GAZEDROP_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             $<$<BOOL:${GAZEDROP_SANITIZE}>:GAZEDROP_SANITIZED>)
  gd_use_test_pch(${name})
  # Four test files per compile: each compile of a test file spends about a second loading the
  # precompiled header and parsing the project's headers before its own code (docs/building.md).
  set_target_properties(${name} PROPERTIES UNITY_BUILD ${GAZEDROP_UNITY} UNITY_BUILD_BATCH_SIZE 4)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${gd_test_timeout})
endfunction()

gd_test(test_util util/test_csv.cpp util/test_json_parse.cpp util/test_problem.cpp util/test_fs.cpp util/test_hash.cpp util/test_fast_log.cpp util/test_stats.cpp)
gd_test(test_drive drive/test_drive_reader.cpp drive/test_drive_writer.cpp drive/test_frame_cache.cpp
        drive/test_dataset.cpp drive/test_hostile_drives.cpp drive/test_video_drive.cpp)
gd_test(test_gaze gaze/test_gaze_map.cpp gaze/test_saliency_metrics.cpp gaze/test_saliency_reference.cpp
        gaze/test_saliency_io.cpp gaze/test_frame_gaze_stats.cpp gaze/test_gaze_eval.cpp)
gd_test(test_labels labels/test_segments.cpp labels/test_label_store.cpp labels/test_kill.cpp)
gd_test(test_views views/test_text_canvas.cpp)
gd_test(test_tui tui/test_controller.cpp tui/test_screens.cpp tui/test_tmux_e2e.cpp tui/test_flags_config.cpp
         tui/test_retrain_failures.cpp tui/test_jobs.cpp tui/test_docs_tables.cpp tui/test_compare.cpp
         tui/test_bad_data.cpp)
add_dependencies(test_tui gazedrop)
target_compile_definitions(test_tui PRIVATE GAZEDROP_REALDATA="${PROJECT_SOURCE_DIR}/../shared/realdata")
gd_test(test_faults faults/test_app_faults.cpp)
add_dependencies(test_faults gazedrop)
gd_test(test_cli app/test_cli_info.cpp app/test_cli_gaze.cpp app/test_cli_train.cpp app/test_cli_export.cpp
        app/test_cli_drive.cpp app/test_report.cpp app/test_cli_provenance.cpp
        app/test_cli_video_drive.cpp app/test_cli_mpi.cpp)
gd_test(test_export export/test_export.cpp export/test_chart.cpp export/test_gaze_trail.cpp)
gd_test(test_train train/test_dataset.cpp train/test_trainer.cpp train/test_shards.cpp infer/test_predictor.cpp)
add_dependencies(test_cli gazedrop)
gd_test(test_gaze_net train/test_gaze_trainer.cpp app/test_cli_gaze_net.cpp)
add_dependencies(test_gaze_net gazedrop)
gd_test(test_import import/test_gaze_formats.cpp import/test_gaze_import.cpp
        import/test_udacity.cpp import/test_import_cli.cpp import/test_import_realdata.cpp
        import/test_table_reader.cpp import/test_import_robustness.cpp import/test_align.cpp
        import/test_video_import.cpp import/test_dreyeve_drive.cpp import/test_align_clock.cpp
        import/test_pupil_events.cpp)
# The real public recordings beside the project (never committed); their tests skip when absent.
target_compile_definitions(test_import PRIVATE GAZEDROP_REALDATA="${PROJECT_SOURCE_DIR}/../shared/realdata")
add_dependencies(test_import gazedrop)
gd_test(test_sim sim/test_geometry.cpp sim/test_scenario.cpp sim/test_expert.cpp sim/test_gaze_model.cpp
        sim/test_render.cpp sim/test_cli_sim.cpp sim/test_closed_loop.cpp)
add_dependencies(test_sim gazedrop)
gd_test(test_nn nn/nn_test_support.cpp nn/test_layers.cpp nn/test_modulated_dropout.cpp nn/test_pilotnet.cpp nn/test_adam.cpp nn/test_model_file.cpp
        nn/test_golden.cpp nn/test_thread_pool.cpp nn/test_model_file_fuzz.cpp nn/test_gaze_net.cpp nn/test_gaze_model.cpp)
gd_test(test_nn_alloc nn/test_no_allocation.cpp)
