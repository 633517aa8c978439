// A drive's content hash: what a model records of each training drive, so that `eval` can tell when
// it evaluates a drive the model was trained on, whatever its folder is called now
// (docs/model-format.md, "training").
#pragma once
#include <string>

#include "core/drive/drive.hpp"

namespace gd {

// FNV-1a 64 (16 hex digits) over the frame count, every frame's time and steering and every gaze
// sample (time, x, y, validity): a drive copied or renamed keeps it; an edited steering or gaze does not.
std::string drive_content_hash(const Drive& d);

}  // namespace gd
