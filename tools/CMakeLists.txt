# Small drive fixtures for the tests (and, before the simulator, for sample_data).
add_library(gazedrop_fixture STATIC fixture_drive.cpp nn_golden.cpp)
target_include_directories(gazedrop_fixture PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gazedrop_fixture PUBLIC gazedrop_core PRIVATE gazedrop_flags)
gd_use_pch(gazedrop_fixture)

add_executable(make_fixture_drive make_fixture_drive.cpp)
target_link_libraries(make_fixture_drive PRIVATE gazedrop_fixture gazedrop_flags)
gd_use_pch(make_fixture_drive)

# The seeded model that tools/torch_golden.py reads to write tests/data/nn/ (see docs/model-format.md).
add_executable(nn_golden_model nn_golden_model.cpp)
target_link_libraries(nn_golden_model PRIVATE gazedrop_fixture gazedrop_flags)
gd_use_pch(nn_golden_model)
