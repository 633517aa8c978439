#include "core/labels/segments.hpp"

#include <algorithm>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/drive/drive.hpp"

namespace gd {

const char* to_string(SegmentKind k) { return k == SegmentKind::overtake ? "overtake" : "exclude"; }

std::optional<SegmentKind> segment_kind_from_string(const std::string& s) {
  if (s == "overtake") return SegmentKind::overtake;
  if (s == "exclude") return SegmentKind::exclude;
  return std::nullopt;
}

std::string to_string(const Segment& s) {
  return std::string(to_string(s.kind)) + " " + std::to_string(s.start) + "-" + std::to_string(s.end - 1);
}

Segments normalise(Segments s) {
  std::sort(s.begin(), s.end(), [](const Segment& a, const Segment& b) {
    if (a.kind != b.kind) return a.kind < b.kind;
    return a.start != b.start ? a.start < b.start : a.end < b.end;
  });
  Segments out;
  for (const Segment& seg : s) {
    if (!out.empty() && out.back().kind == seg.kind && seg.start < out.back().end)
      out.back().end = std::max(out.back().end, seg.end);
    else
      out.push_back(seg);
  }
  std::sort(out.begin(), out.end(), [](const Segment& a, const Segment& b) {
    if (a.start != b.start) return a.start < b.start;
    if (a.end != b.end) return a.end < b.end;
    return a.kind < b.kind;
  });
  return out;
}

Segments segments_from_button(const std::vector<bool>& button) {
  Segments out;
  long n = static_cast<long>(button.size());
  for (long i = 0; i < n;) {
    if (!button[static_cast<std::size_t>(i)]) {
      ++i;
      continue;
    }
    long j = i;
    while (j < n && button[static_cast<std::size_t>(j)]) ++j;
    out.push_back({SegmentKind::overtake, i, j});
    i = j;
  }
  return out;
}

LabelEdit LabelEdit::add(Segment s) {
  LabelEdit e;
  e.op = Op::add;
  e.target = s;
  return e;
}
LabelEdit LabelEdit::remove(Segment s) {
  LabelEdit e;
  e.op = Op::remove;
  e.target = s;
  return e;
}
LabelEdit LabelEdit::set_start(Segment s, long v) {
  LabelEdit e;
  e.op = Op::set_start;
  e.target = s;
  e.value = v;
  return e;
}
LabelEdit LabelEdit::set_end(Segment s, long v) {
  LabelEdit e;
  e.op = Op::set_end;
  e.target = s;
  e.value = v;
  return e;
}
LabelEdit LabelEdit::split(Segment s, long at) {
  LabelEdit e;
  e.op = Op::split;
  e.target = s;
  e.value = at;
  return e;
}
LabelEdit LabelEdit::merge(Segment a, Segment b) {
  LabelEdit e;
  e.op = Op::merge;
  e.target = a;
  e.other = b;
  return e;
}
LabelEdit LabelEdit::set_kind(Segment s, SegmentKind k) {
  LabelEdit e;
  e.op = Op::set_kind;
  e.target = s;
  e.kind = k;
  return e;
}
LabelEdit LabelEdit::restore(Segments s, std::string label) {
  LabelEdit e;
  e.op = Op::restore;
  e.segments = std::move(s);
  e.label = std::move(label);
  return e;
}

LabelEdit LabelEdit::exclude(long start, long end) {
  LabelEdit e;
  e.op = Op::exclude;
  e.target = {SegmentKind::exclude, start, end};
  return e;
}

static const char* op_name(LabelEdit::Op op) {
  switch (op) {
    case LabelEdit::Op::add:
      return "add";
    case LabelEdit::Op::remove:
      return "remove";
    case LabelEdit::Op::set_start:
      return "set_start";
    case LabelEdit::Op::set_end:
      return "set_end";
    case LabelEdit::Op::split:
      return "split";
    case LabelEdit::Op::merge:
      return "merge";
    case LabelEdit::Op::set_kind:
      return "set_kind";
    case LabelEdit::Op::restore:
      return "restore";
    case LabelEdit::Op::exclude:
      return "exclude";
  }
  return "?";
}

static nlohmann::json segment_json(const Segment& s) {
  return {{"kind", to_string(s.kind)}, {"start", s.start}, {"end", s.end}};
}

static Segment segment_from(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("kind") || !j.contains("start") || !j.contains("end") || !j["kind"].is_string() ||
      !j["start"].is_number_integer() || !j["end"].is_number_integer())
    throw std::invalid_argument("expected a segment {kind, start, end}, found " + j.dump());
  auto kind = segment_kind_from_string(j["kind"].get<std::string>());
  if (!kind) throw std::invalid_argument("expected kind 'overtake' or 'exclude', found " + j["kind"].dump());
  // Checked before narrowing: 2^64 - 1 must not become -1.
  for (const char* key : {"start", "end"})
    if (j[key].is_number_unsigned() && j[key].get<std::uint64_t>() > static_cast<std::uint64_t>(max_frame_count))
      throw std::invalid_argument(std::string(key) + ": expected a frame number <= " + std::to_string(max_frame_count) +
                                  ", found " + j[key].dump());
  return {*kind, j["start"].get<long>(), j["end"].get<long>()};
}

nlohmann::json segments_to_json(const Segments& s) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& seg : s) a.push_back(segment_json(seg));
  return a;
}

nlohmann::json LabelEdit::to_json() const {
  nlohmann::json j = {{"op", op_name(op)}};
  switch (op) {
    case Op::restore:
      j["segments"] = segments_to_json(segments);
      j["label"] = label;
      break;
    case Op::merge:
      j["target"] = segment_json(target);
      j["other"] = segment_json(other);
      break;
    case Op::set_kind:
      j["target"] = segment_json(target);
      j["kind"] = to_string(kind);
      break;
    case Op::set_start:
    case Op::set_end:
    case Op::split:
      j["target"] = segment_json(target);
      j["value"] = value;
      break;
    default:
      j["target"] = segment_json(target);
  }
  return j;
}

LabelEdit LabelEdit::from_json(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("op") || !j["op"].is_string())
    throw std::invalid_argument("expected an edit with 'op'");
  std::string op = j["op"].get<std::string>();
  auto value = [&] {
    if (!j.contains("value") || !j["value"].is_number_integer())
      throw std::invalid_argument("expected an integer 'value'");
    return j["value"].get<long>();
  };
  auto target = [&] {
    if (!j.contains("target")) throw std::invalid_argument("expected a 'target' segment");
    return segment_from(j["target"]);
  };
  if (op == "add") return add(target());
  if (op == "remove") return remove(target());
  if (op == "set_start") return set_start(target(), value());
  if (op == "set_end") return set_end(target(), value());
  if (op == "split") return split(target(), value());
  if (op == "exclude") {
    const Segment t = target();
    if (t.kind != SegmentKind::exclude) throw std::invalid_argument("exclude: expected a target of kind 'exclude'");
    return exclude(t.start, t.end);
  }
  if (op == "merge") {
    if (!j.contains("other")) throw std::invalid_argument("expected an 'other' segment");
    return merge(target(), segment_from(j["other"]));
  }
  if (op == "set_kind") {
    auto k = j.contains("kind") && j["kind"].is_string() ? segment_kind_from_string(j["kind"].get<std::string>())
                                                         : std::nullopt;
    if (!k) throw std::invalid_argument("expected 'kind' overtake or exclude");
    return set_kind(target(), *k);
  }
  if (op == "restore") {
    if (!j.contains("segments") || !j["segments"].is_array())
      throw std::invalid_argument("expected a 'segments' array");
    Segments s;
    for (const auto& e : j["segments"]) s.push_back(segment_from(e));
    return restore(std::move(s), j.value("label", std::string("restore")));
  }
  throw std::invalid_argument("expected a known op, found '" + op + "'");
}

std::string LabelEdit::describe() const {
  switch (op) {
    case Op::add:
      return "add " + to_string(target);
    case Op::remove:
      return "delete " + to_string(target);
    case Op::set_start:
      return "move start of " + to_string(target) + " to " + std::to_string(value);
    case Op::set_end:
      return "move end of " + to_string(target) + " to " + std::to_string(value - 1);
    case Op::split:
      return "split " + to_string(target) + " at " + std::to_string(value);
    case Op::merge:
      return "merge " + to_string(target) + " and " + to_string(other);
    case Op::set_kind:
      return "make " + to_string(target) + " " + gd::to_string(kind);
    case Op::restore:
      return label.empty() ? "restore" : label;
    case Op::exclude:
      return to_string(target);
  }
  return "?";
}

static void check_range(const Segment& s, long n) {
  if (s.start < 0 || s.end > n || s.start >= s.end)
    throw std::invalid_argument("expected a segment within frames 0.." + std::to_string(n - 1) + ", found " +
                                std::to_string(s.start) + "-" + std::to_string(s.end - 1));
}

static Segments::const_iterator find_segment(const Segments& s, const Segment& target) {
  auto it = std::find(s.begin(), s.end(), target);
  if (it == s.end()) throw std::invalid_argument("no segment " + to_string(target));
  return it;
}

Segments apply_edit(const Segments& current, const LabelEdit& e, long n) {
  Segments out = current;
  using Op = LabelEdit::Op;
  switch (e.op) {
    case Op::add:
      check_range(e.target, n);
      out.push_back(e.target);
      break;
    case Op::remove:
      out.erase(out.begin() + (find_segment(out, e.target) - out.cbegin()));
      break;
    case Op::set_start:
    case Op::set_end:
    case Op::set_kind: {
      auto it = out.begin() + (find_segment(out, e.target) - out.cbegin());
      Segment s = *it;
      if (e.op == Op::set_start)
        s.start = e.value;
      else if (e.op == Op::set_end)
        s.end = e.value;
      else
        s.kind = e.kind;
      check_range(s, n);
      *it = s;
      break;
    }
    case Op::split: {
      auto it = out.begin() + (find_segment(out, e.target) - out.cbegin());
      if (e.value <= e.target.start || e.value >= e.target.end)
        throw std::invalid_argument("expected a split point inside " + to_string(e.target) + ", found " +
                                    std::to_string(e.value));
      Segment second = *it;
      it->end = e.value;
      second.start = e.value;
      out.push_back(second);
      break;
    }
    case Op::merge: {
      if (e.target.kind != e.other.kind || e.target == e.other)
        throw std::invalid_argument("expected two different segments of one kind, found " + to_string(e.target) +
                                    " and " + to_string(e.other));
      find_segment(out, e.target);
      find_segment(out, e.other);
      Segment m{e.target.kind, std::min(e.target.start, e.other.start), std::max(e.target.end, e.other.end)};
      std::erase(out, e.target);
      std::erase(out, e.other);
      out.push_back(m);
      break;
    }
    case Op::restore:
      out = e.segments;
      for (const auto& s : out) check_range(s, n);
      break;
    case Op::exclude: {
      const Segment& ex = e.target;
      if (ex.kind != SegmentKind::exclude)
        throw std::invalid_argument("expected an exclude range, found " + to_string(ex));
      check_range(ex, n);
      Segments cut;
      for (const Segment& s : out) {
        if (s.kind != SegmentKind::overtake || s.end <= ex.start || ex.end <= s.start) {
          cut.push_back(s);
          continue;
        }
        if (s.start < ex.start) cut.push_back({s.kind, s.start, ex.start});
        if (ex.end < s.end) cut.push_back({s.kind, ex.end, s.end});
      }
      cut.push_back(ex);
      out = std::move(cut);
      break;
    }
  }
  return normalise(std::move(out));
}

std::optional<Segment> segment_at(const Segments& s, long frame, std::optional<SegmentKind> kind) {
  std::optional<Segment> best;
  for (const auto& seg : s)
    if (seg.contains(frame) && (!kind || seg.kind == *kind) && (!best || seg.length() < best->length())) best = seg;
  return best;
}

bool in_segment(const Segments& s, long frame, SegmentKind kind) { return segment_at(s, frame, kind).has_value(); }

}  // namespace gd
