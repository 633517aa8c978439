#include "core/drive/drive_hash.hpp"

#include "core/util/hash.hpp"

namespace gd {

std::string drive_content_hash(const Drive& d) {
  Fnv64 h;
  h.add_value(static_cast<std::int64_t>(d.frame_count()));
  for (const FrameRow& r : d.frames()) h.add_value(r.t).add_value(r.steering);
  for (const GazeSample& g : d.gaze()) {
    h.add_value(g.t).add_value(g.x).add_value(g.y);
    h.add_value(static_cast<std::uint8_t>(g.valid));
  }
  return h.hex();
}

}  // namespace gd
