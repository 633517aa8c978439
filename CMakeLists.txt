cmake_minimum_required(VERSION 3.25)
project(gazedrop VERSION 0.1.0 LANGUAGES CXX)

# gazedrop: review and annotate recorded drives with the driver's gaze, and train/run the
# gaze-modulated-dropout imitation model (Chen et al., IROS 2019). See README.md and docs/.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GAZEDROP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GAZEDROP_NATIVE "Compile for the build machine's CPU (-march=native, enables AVX-512 kernels)" ON)
option(GAZEDROP_BUILD_TESTS "Build the test suite" ON)
option(GAZEDROP_BUILD_BENCH "Build the benchmarks" ON)
option(GAZEDROP_FUZZ "Build the libFuzzer harnesses (clang; docs/testing.md) instead of their replay drivers" OFF)

option(GAZEDROP_PCH "Precompile the third-party headers that most files include (docs/building.md)" ON)
option(GAZEDROP_UNITY "Compile the part libraries and the test programs four sources at a time (docs/building.md)" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # ccache caches compiles that use a precompiled header only with this sloppiness (its manual,
  # "Precompiled headers"); CMake's -include of the header is the form it supports.
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime ${CCACHE_PROGRAM})
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
set(CURSES_NEED_NCURSES TRUE)
set(CURSES_NEED_WIDE TRUE)
find_package(Curses REQUIRED)
# Data-parallel training over MPI (docs/training.md, "Several processes"): on when Open MPI's
# development files are there (tools/setup.sh installs them); without, training runs on one process.
find_package(MPI COMPONENTS CXX QUIET)
option(GAZEDROP_MPI "Train data-parallel over MPI when started by mpirun" ${MPI_CXX_FOUND})
if(GAZEDROP_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "GAZEDROP_MPI is on but no MPI was found: apt-get install libopenmpi-dev openmpi-bin")
endif()

# Flags for our own targets only (not for third-party code).
add_library(gazedrop_flags INTERFACE)
target_compile_options(gazedrop_flags INTERFACE -Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 warns falsely inside libstdc++ on std::string concatenation (GCC bugs 105329, 105651).
  # When the headers come from a precompiled header (docs/building.md), GCC 12 no longer silences
  # its middle-end warnings inside system headers: the same false positives then show as
  # -Wstringop-overflow, -Wstringop-overread and -Warray-bounds in every `"literal" + std::string`,
  # and -Wmaybe-uninitialized inside nlohmann/json (a std::optional<json>, which GCC 12 flags in
  # core/labels/journal.cpp even without it). The sanitizer run checks those accesses.
  target_compile_options(gazedrop_flags INTERFACE -Wno-restrict)
  if(GAZEDROP_PCH)
    target_compile_options(gazedrop_flags INTERFACE -Wno-stringop-overflow -Wno-stringop-overread -Wno-array-bounds
                                                    -Wno-maybe-uninitialized)
  endif()
endif()
if(GAZEDROP_NATIVE)
  target_compile_options(gazedrop_flags INTERFACE -march=native)
endif()
if(GAZEDROP_SANITIZE)
  target_compile_options(gazedrop_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(gazedrop_flags INTERFACE -fsanitize=address,undefined)
endif()
if(GAZEDROP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GAZEDROP_FUZZ needs clang (libFuzzer): CC=clang-14 CXX=clang++-14 cmake ...")
  endif()
  # Coverage for libFuzzer in our code; the harnesses link the fuzzer itself (tests/fuzz). -O1 builds
  # in half the time of -O2 and runs nearly as fast under ASan.
  target_compile_options(gazedrop_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                                                  -O1 -gline-tables-only)
  target_link_options(gazedrop_flags INTERFACE -fsanitize=address,undefined)
endif()
# The source tree's sample_data, the last place `gazedrop` with no argument looks.
target_compile_definitions(gazedrop_flags INTERFACE GAZEDROP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

include(cmake/precompiled_headers.cmake)

add_subdirectory(core)
add_subdirectory(views)
add_subdirectory(app)
add_subdirectory(tools)

if(GAZEDROP_BUILD_TESTS OR GAZEDROP_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
if(GAZEDROP_BUILD_TESTS AND NOT GAZEDROP_FUZZ)
  add_subdirectory(tests)
endif()
if(GAZEDROP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
