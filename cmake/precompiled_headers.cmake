# Precompiled headers (docs/building.md): nlohmann/json, OpenCV and the standard headers that most
# files include are parsed once per build instead of once per file. Two headers: one for the
# product's code and one for the tests (the same plus gtest). CLI11 is in neither: its header
# defines global objects, so it would cost code generation in every file; it stays in the files
# that define options.
#   gd_use_pch(TARGET)        the product's precompiled header
#   gd_use_test_pch(TARGET)   the tests' precompiled header
set(gd_pch_headers
  <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio> <cstring> <filesystem> <functional>
  <iostream> <map> <memory> <mutex> <optional> <span> <sstream> <string> <string_view> <thread> <vector>
  <nlohmann/json.hpp> <opencv2/core.hpp> <opencv2/imgproc.hpp> <opencv2/imgcodecs.hpp>)

if(GAZEDROP_PCH)
  # A target of its own holds each header, so that every target reusing it has the same flags.
  file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/pch/empty.cpp CONTENT "// source of the precompiled-header targets\n")
  add_library(gd_pch OBJECT ${PROJECT_BINARY_DIR}/pch/empty.cpp)
  target_link_libraries(gd_pch PRIVATE gazedrop_third_party gazedrop_flags)
  target_precompile_headers(gd_pch PRIVATE ${gd_pch_headers})
endif()

function(gd_use_pch target)
  if(GAZEDROP_PCH)
    target_precompile_headers(${target} REUSE_FROM gd_pch)
  endif()
endfunction()

function(gd_use_test_pch target)
  if(GAZEDROP_PCH)
    if(NOT TARGET gd_test_pch)  # made on first use, in tests/, where GTest is found
      add_library(gd_test_pch OBJECT ${PROJECT_BINARY_DIR}/pch/empty.cpp)
      target_link_libraries(gd_test_pch PRIVATE gazedrop_third_party GTest::gtest gazedrop_flags)
      target_precompile_headers(gd_test_pch PRIVATE ${gd_pch_headers} <gtest/gtest.h>)
    endif()
    target_precompile_headers(${target} REUSE_FROM gd_test_pch)
  endif()
endfunction()
