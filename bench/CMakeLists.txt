# Google Benchmark programs: speed and memory targets live here, not in timed tests.
find_package(benchmark REQUIRED)
add_executable(bench_gaze bench_gaze.cpp)
target_link_libraries(bench_gaze PRIVATE gazedrop_core gazedrop_fixture benchmark::benchmark gazedrop_flags)
add_executable(bench_nn bench_nn.cpp)
target_link_libraries(bench_nn PRIVATE gazedrop_core benchmark::benchmark gazedrop_flags)
