# One fuzz harness per reader (docs/testing.md). With GAZEDROP_FUZZ (clang) each becomes a libFuzzer
# program fuzz_<name>. In every build the same source is also linked with replay_main.cpp into
# replay_<name>, and ctest replays its corpus, corpus/<name>/, through it (under the sanitizers in CI).
set(GAZEDROP_FUZZ_TARGETS
  drive_json frames_csv gaze_csv gaze_maps labels_json labels_journal dataset_json
  driving_model gaze_model gaze_cache prediction_cache
  import_udacity import_pupil import_tobii_csv import_tobii_tsv import_dreyeve import_datad video_index)

# The harnesses need the readers' parts, not the simulator, training or export (docs/architecture.md).
set(reader_core gd_drive gd_labels gd_gaze gd_nn gd_import gd_infer)

add_library(gazedrop_fuzz_support STATIC fuzz_support.cpp)
target_include_directories(gazedrop_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR})  # tests/fuzz/ headers
target_link_libraries(gazedrop_fuzz_support PUBLIC ${reader_core} PRIVATE gazedrop_flags)
gd_use_pch(gazedrop_fuzz_support)
# The replay driver's main(), compiled once for all the replay programs.
add_library(gazedrop_replay_main STATIC replay_main.cpp)
target_link_libraries(gazedrop_replay_main PRIVATE gazedrop_flags)

foreach(t IN LISTS GAZEDROP_FUZZ_TARGETS)
  if(GAZEDROP_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${t} PRIVATE gazedrop_fuzz_support gazedrop_flags)
    gd_use_pch(fuzz_${t})
  endif()
  add_executable(replay_${t} fuzz_${t}.cpp)
  target_link_libraries(replay_${t} PRIVATE gazedrop_fuzz_support gazedrop_replay_main gazedrop_flags)
  gd_use_pch(replay_${t})
  add_test(NAME fuzz_replay.${t} COMMAND replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  set_tests_properties(fuzz_replay.${t} PROPERTIES TIMEOUT 120 LABELS fuzz_replay
                       ENVIRONMENT "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
endforeach()

# Writes the binary seeds of corpus/ (models and caches cannot be cut from sample_data).
add_executable(make_fuzz_seeds make_fuzz_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE gazedrop_fuzz_support gazedrop_flags)
gd_use_pch(make_fuzz_seeds)
