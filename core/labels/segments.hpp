// Label segments over frame ranges [start, end) and the edits a reviewer makes to them. Edits are
// pure functions of (segments, edit) so that the journal replays exactly what the user did.
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

namespace gd {

enum class SegmentKind { overtake, exclude };
const char* to_string(SegmentKind k);
std::optional<SegmentKind> segment_kind_from_string(const std::string& s);

struct Segment {
  SegmentKind kind = SegmentKind::overtake;
  long start = 0, end = 0;  // [start, end)
  bool contains(long frame) const { return frame >= start && frame < end; }
  long length() const { return end - start; }
  bool operator==(const Segment&) const = default;
};
std::string to_string(const Segment& s);  // "overtake 120-180" (inclusive display)

using Segments = std::vector<Segment>;

// Sorted by (start, end, kind); overlapping segments of one kind merged (touching ones are not,
// so that a split stays split).
Segments normalise(Segments s);

// Runs of overtake_button = 1 as overtake segments (the labels before the first save).
Segments segments_from_button(const std::vector<bool>& overtake_button);

struct LabelEdit {
  // exclude: the target range (kind exclude) becomes an exclude segment and is cut out of every
  // overtake segment it overlaps (an overtake around it keeps its parts before and after, as two
  // segments); one edit, so one undo restores the overtake whole (docs/review-tui.md).
  enum class Op { add, remove, set_start, set_end, split, merge, set_kind, restore, exclude };
  Op op = Op::add;
  Segment target;  // the segment acted on; for add, the new one
  Segment other;   // merge: the second segment
  long value = 0;  // set_start / set_end: the new bound; split: the first frame of the second part
  SegmentKind kind = SegmentKind::overtake;  // set_kind: the new kind
  Segments segments;                         // restore (undo/redo): the whole resulting list
  std::string label;                         // for messages and the journal: "undo", "redo" (restore only)

  static LabelEdit add(Segment s);
  static LabelEdit remove(Segment s);
  static LabelEdit set_start(Segment s, long v);
  static LabelEdit set_end(Segment s, long v);
  static LabelEdit split(Segment s, long at);
  static LabelEdit merge(Segment a, Segment b);
  static LabelEdit set_kind(Segment s, SegmentKind k);
  static LabelEdit restore(Segments s, std::string label);
  static LabelEdit exclude(long start, long end);  // frames [start, end)

  nlohmann::json to_json() const;
  static LabelEdit from_json(const nlohmann::json& j);  // throws std::invalid_argument
  std::string describe() const;                         // "add overtake 120-180"
};

// Applies an edit to normalised segments of a drive with `frame_count` frames. Throws
// std::invalid_argument with a user-facing reason when the edit does not apply.
Segments apply_edit(const Segments& current, const LabelEdit& edit, long frame_count);

// The segment of `kind` (any kind when nullopt) that contains the frame; the shortest wins.
std::optional<Segment> segment_at(const Segments& s, long frame, std::optional<SegmentKind> kind = std::nullopt);
bool in_segment(const Segments& s, long frame, SegmentKind kind);

nlohmann::json segments_to_json(const Segments& s);

}  // namespace gd
