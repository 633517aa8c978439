# app: the gazedrop executable. main, the CLI subcommands, and (later) the TUI's event loop.
add_executable(gazedrop main.cpp cli_support.cpp command_info.cpp command_sim.cpp sample_data.cpp)
target_link_libraries(gazedrop PRIVATE gazedrop_core gazedrop_views CLI11::CLI11 gazedrop_flags)
