# core: everything but the terminal (no ncurses, no global state), one static library per part
# (docs/architecture.md). A part sees only the headers of the parts it links: each part's folder is
# reachable through its own include root in the build tree (parts/<name>/core/<name>, a link to the
# source folder), and no part has the source tree itself on its include path. An include of a part
# that a part may not use therefore fails to compile.
add_library(gazedrop_third_party INTERFACE)
target_link_libraries(gazedrop_third_party INTERFACE ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(gazedrop_third_party SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})

# gd_part(NAME SOURCES... [USES part...] [USES_PRIVATE part...]): the library gd_NAME from the
# part's folder. USES: parts its headers expose (PUBLIC); USES_PRIVATE: parts only its sources use.
function(gd_part name)
  cmake_parse_arguments(P "" "" "SOURCES;USES;USES_PRIVATE" ${ARGN})
  add_library(gd_${name} STATIC ${P_SOURCES})
  set(root ${PROJECT_BINARY_DIR}/parts/${name})
  file(MAKE_DIRECTORY ${root}/core)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${root}/core/${name} SYMBOLIC)
  target_include_directories(gd_${name} PUBLIC ${root})
  list(TRANSFORM P_USES PREPEND gd_)
  list(TRANSFORM P_USES_PRIVATE PREPEND gd_)
  target_link_libraries(gd_${name} PUBLIC gazedrop_third_party ${P_USES} PRIVATE ${P_USES_PRIVATE} gazedrop_flags)
  gd_use_pch(gd_${name})
  # Four sources per compile (docs/building.md); a source with flags of its own compiles alone.
  set_target_properties(gd_${name} PROPERTIES UNITY_BUILD ${GAZEDROP_UNITY} UNITY_BUILD_BATCH_SIZE 4)
endfunction()

add_subdirectory(util)
add_subdirectory(drive)
add_subdirectory(labels)
add_subdirectory(gaze)
add_subdirectory(nn)
add_subdirectory(input)
add_subdirectory(train)
add_subdirectory(infer)
add_subdirectory(export)
add_subdirectory(import)
add_subdirectory(sim)

# All of core, for the app, the tools, the benchmarks and the tests, which may include anything.
add_library(gazedrop_core INTERFACE)
target_include_directories(gazedrop_core INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(gazedrop_core INTERFACE gd_util gd_drive gd_labels gd_gaze gd_nn gd_input gd_train gd_infer
                                              gd_export gd_import gd_sim)
