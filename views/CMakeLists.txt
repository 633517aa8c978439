# views: panels drawn on a Canvas from application state. No file access, no models; ncurses only
# inside the ncurses Canvas implementation (and for key codes in the keymap).
add_library(gazedrop_views STATIC canvas.cpp text_canvas.cpp ncurses_canvas.cpp palette.cpp actions.cpp commands.cpp
            frame_view.cpp timeline_view.cpp panels.cpp screen.cpp)
# Views see the types of labels and gaze (and what those expose), nothing else of core: their own
# include root, as core's parts have (core/CMakeLists.txt).
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/parts/views)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/parts/views/views SYMBOLIC)
target_include_directories(gazedrop_views PUBLIC ${PROJECT_BINARY_DIR}/parts/views)
target_include_directories(gazedrop_views PRIVATE ${CURSES_INCLUDE_DIRS})
target_compile_definitions(gazedrop_views PRIVATE NCURSES_WIDECHAR=1)
target_link_libraries(gazedrop_views PUBLIC gd_labels gd_gaze ${CURSES_LIBRARIES} PRIVATE gazedrop_flags)
gd_use_pch(gazedrop_views)
