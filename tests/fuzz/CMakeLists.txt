# One fuzz harness per reader (docs/testing.md). With GAZEDROP_FUZZ (clang) each becomes a libFuzzer
# program fuzz_<name>. In every build the same source is also linked with replay_main.cpp into
# replay_<name>, and ctest replays its corpus, corpus/<name>/, through it (under the sanitizers in CI).
set(GAZEDROP_FUZZ_TARGETS
  drive_json frames_csv gaze_csv gaze_maps labels_json labels_journal dataset_json
  driving_model gaze_model gaze_cache prediction_cache
  import_udacity import_pupil import_tobii_csv import_tobii_tsv import_dreyeve import_datad)

set(reader_core gazedrop_core)
if(GAZEDROP_FUZZ)
  # The harnesses need the readers, not the simulator, training, export or inference: compiling only
  # these sources with clang and the sanitizers halves the fuzz build.
  get_target_property(core_sources gazedrop_core SOURCES)
  list(FILTER core_sources EXCLUDE REGEX "/(sim|train|export)/|/infer/(predictor|drive_predictions)|/gaze/(estimate_drive|estimated_gaze|gaze_eval|frame_gaze_stats|saliency)")
  add_library(gazedrop_fuzz_core STATIC ${core_sources})
  target_include_directories(gazedrop_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR})
  target_include_directories(gazedrop_fuzz_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(gazedrop_fuzz_core
    PUBLIC ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads PRIVATE gazedrop_flags)
  set(reader_core gazedrop_fuzz_core)
endif()

add_library(gazedrop_fuzz_support STATIC fuzz_support.cpp)
target_include_directories(gazedrop_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gazedrop_fuzz_support PUBLIC ${reader_core} PRIVATE gazedrop_flags)

foreach(t IN LISTS GAZEDROP_FUZZ_TARGETS)
  if(GAZEDROP_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${t} PRIVATE gazedrop_fuzz_support gazedrop_flags)
  endif()
  add_executable(replay_${t} fuzz_${t}.cpp replay_main.cpp)
  target_link_libraries(replay_${t} PRIVATE gazedrop_fuzz_support gazedrop_flags)
  add_test(NAME fuzz_replay.${t} COMMAND replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  set_tests_properties(fuzz_replay.${t} PROPERTIES TIMEOUT 120 LABELS fuzz_replay
                       ENVIRONMENT "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
endforeach()

# Writes the binary seeds of corpus/ (models and caches cannot be cut from sample_data).
add_executable(make_fuzz_seeds make_fuzz_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE gazedrop_fuzz_support gazedrop_flags)
