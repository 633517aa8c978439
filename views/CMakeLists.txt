# views: panels drawn on a Canvas from application state. No file access, no models; ncurses only
# inside the ncurses Canvas implementation.
add_library(gazedrop_views STATIC canvas.cpp text_canvas.cpp)
target_include_directories(gazedrop_views PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gazedrop_views PUBLIC gazedrop_core PRIVATE gazedrop_flags)
