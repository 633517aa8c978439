find_package(GTest REQUIRED)
include(GoogleTest)

add_library(gazedrop_testsupport STATIC support/temp_dir.cpp)
target_include_directories(gazedrop_testsupport PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gazedrop_testsupport PUBLIC gazedrop_core gazedrop_fixture GTest::gtest PRIVATE gazedrop_flags)

# gd_test(NAME sources...): one gtest program, each TEST its own ctest entry.
function(gd_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE gazedrop_core gazedrop_views gazedrop_testsupport GTest::gtest_main gazedrop_flags)
  target_compile_definitions(${name} PRIVATE GAZEDROP_BIN="$<TARGET_FILE:gazedrop>"
                                             GAZEDROP_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

gd_test(test_util util/test_csv.cpp util/test_problem.cpp util/test_fs.cpp util/test_hash.cpp)
gd_test(test_drive drive/test_drive_reader.cpp drive/test_drive_writer.cpp drive/test_frame_cache.cpp
        drive/test_dataset.cpp)
gd_test(test_gaze gaze/test_gaze_map.cpp)
gd_test(test_labels labels/test_segments.cpp labels/test_label_store.cpp labels/test_kill.cpp)
gd_test(test_views views/test_text_canvas.cpp)
gd_test(test_cli app/test_cli_info.cpp)
add_dependencies(test_cli gazedrop)
gd_test(test_nn nn/nn_test_support.cpp nn/test_layers.cpp nn/test_modulated_dropout.cpp nn/test_pilotnet.cpp nn/test_adam.cpp nn/test_model_file.cpp
        nn/test_golden.cpp nn/test_thread_pool.cpp nn/test_model_file_fuzz.cpp)
gd_test(test_nn_alloc nn/test_no_allocation.cpp)
