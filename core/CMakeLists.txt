# core: everything but the terminal. No ncurses, no global state.
add_library(gazedrop_core STATIC)
target_include_directories(gazedrop_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gazedrop_core
  PUBLIC ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE gazedrop_flags)
target_include_directories(gazedrop_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# Each concern adds its own sources.
add_subdirectory(util)
add_subdirectory(drive)
add_subdirectory(gaze)
add_subdirectory(labels)
add_subdirectory(train)
add_subdirectory(export)
add_subdirectory(import)
add_subdirectory(sim)
add_subdirectory(nn)
add_subdirectory(infer)
