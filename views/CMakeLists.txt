# views: panels drawn on a Canvas from application state. No file access, no models; ncurses only
# inside the ncurses Canvas implementation (and for key codes in the keymap).
add_library(gazedrop_views STATIC canvas.cpp text_canvas.cpp ncurses_canvas.cpp palette.cpp actions.cpp commands.cpp
            frame_view.cpp timeline_view.cpp panels.cpp screen.cpp)
target_include_directories(gazedrop_views PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(gazedrop_views PRIVATE ${CURSES_INCLUDE_DIRS})
target_compile_definitions(gazedrop_views PRIVATE NCURSES_WIDECHAR=1)
target_link_libraries(gazedrop_views PUBLIC gazedrop_core ${CURSES_LIBRARIES} PRIVATE gazedrop_flags)
