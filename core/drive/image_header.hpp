// The kind and size of a JPEG or PNG file from its header alone (no decode), so that an importer can
// check thousands of frames for one common size in milliseconds.
#pragma once
#include <filesystem>
#include <optional>
#include <string>

#include "core/drive/drive.hpp"

namespace gd {

struct ImageHeader {
  FrameKind kind = FrameKind::png;  // png or jpg
  int width = 0, height = 0;
};

// nullopt when the file is missing, unreadable, not a JPEG/PNG, or its header is cut short;
// `why` (when given) then says which.
std::optional<ImageHeader> read_image_header(const std::filesystem::path& path, std::string* why = nullptr);

}  // namespace gd
