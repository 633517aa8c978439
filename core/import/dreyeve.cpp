// DR(eye)VE etg_samples.txt: space-separated `frame_etg frame_gar X Y event_type code`, the header
// optional. 60 Hz samples of the eye-tracking glasses, whose video runs at 30 fps: the samples of
// glasses frame f get t = f / 30 + k / (30 * max(n, 2)) for the k-th of its n samples (so the second
// of two is 1/60 s later; the few frames with 1 or 3..5 samples keep their times inside the frame).
// X, Y are pixels of the glasses' video (default 960x720, origin top-left); Blink rows, NaN and
// out-of-frame points are valid = 0. --align index uses frame_gar (the roof camera's frame).
#include <cmath>
#include <map>

#include "core/import/data_rows.hpp"
#include "core/import/gaze_import.hpp"
#include "core/util/format.hpp"

namespace gd {

RawGaze read_dreyeve_gaze(const std::string& path, const GazeReadOptions& o, ImportReport& report) {
  const std::string expected = "space-separated rows 'frame_etg frame_gar X Y event_type [code]'";
  TableOptions options;
  options.whitespace = true;
  TableReader in(path, options);
  start_table(in, expected);
  int c_etg = 0, c_gar = 1, c_x = 2, c_y = 3, c_event = 4;
  const auto& head = in.row().fields;
  // A header names frame_etg; a first row of 5+ fields that does not start with a number is one too.
  const bool has_header =
      !head.empty() && (head[0].find("frame") != std::string_view::npos || (head.size() >= 5 && !parse_int(head[0])));
  if (has_header) {
    c_etg = find_column(head, {"frame_etg"});
    c_gar = find_column(head, {"frame_gar"});
    c_x = find_column(head, {"X"});
    c_y = find_column(head, {"Y"});
    c_event = find_column(head, {"event_type"});
    const std::string missing =
        missing_columns({{c_etg, "frame_etg"}, {c_gar, "frame_gar"}, {c_x, "X"}, {c_y, "Y"}, {c_event, "event_type"}});
    if (!missing.empty())
      refuse_header(path, in.row().line, "a header 'frame_etg frame_gar X Y event_type code' (or none)", head, ' ',
                    missing, "dreyeve");
  }
  const FrameSize size = o.frame_size.value_or(FrameSize{960, 720});
  const std::size_t needed = static_cast<std::size_t>(std::max({c_etg, c_gar, c_x, c_y, c_event})) + 1;
  RawGaze raw;
  raw.device = "SMI ETG glasses (DR(eye)VE)";
  raw.time_column = "frame_etg";
  raw.index_column = "frame_gar";
  std::vector<long> etg;  // per sample, for the time spreading below
  std::map<std::string, long> events;
  // A row without the fields: the format expected, and another separator that would explain it.
  auto short_row = [&](const CsvRow& row) {
    std::string msg = "expected " + expected + ", found " + std::to_string(row.fields.size()) + " field" +
                      (row.fields.size() == 1 ? "" : "s");
    std::string sep = row.fields.empty() ? "" : other_separator(row.fields[0], ' ');
    if (!sep.empty()) msg += " (the fields seem separated by " + sep + ")";
    return msg;
  };
  DataRows rows(in, {.count = needed, .first_never_truncated = true, .message = short_row}, report, !has_header);
  while (rows.next()) {
    if (rows.first()) {
      rows.reserve(raw.samples);
      rows.reserve(etg);
      if (rows.row().fields.size() < needed) {  // not a damaged row but another kind of file: one message
        std::string msg = short_row(rows.row());
        std::string guess = guess_format(in.head(), "dreyeve");
        if (!guess.empty()) msg += "; this looks like " + guess;
        throw InputError(path, rows.line(), "", msg);
      }
    }
    if (!rows.fits()) continue;
    auto field = [&](int c) { return rows.field(c); };
    auto f_etg = parse_int(field(c_etg)), f_gar = parse_int(field(c_gar));
    if (!f_etg || *f_etg < 0 || !f_gar || *f_gar < 0) {
      rows.error(
          !f_etg || *f_etg < 0 ? "frame_etg" : "frame_gar",
          "expected a frame number >= 0, found " + describe_field(!f_etg || *f_etg < 0 ? field(c_etg) : field(c_gar)));
      continue;
    }
    // Whitespace-separated fields are never empty: X and Y are numbers or NaN.
    double x, y;
    if (!rows.position(c_x, c_y, "X", "Y", "a number of pixels or NaN", x, y)) continue;
    std::string event(field(c_event));
    ++events[event];
    RawGazeSample s;
    s.line = rows.line();
    s.index = static_cast<long>(*f_gar);
    if (event == "Blink")
      report.invalid.add("blink", s.line);
    else if (!std::isfinite(x) || !std::isfinite(y))
      report.invalid.add("position NaN (tracking lost)", s.line);
    else if (x < 0 || x > size.width || y < 0 || y > size.height)
      report.invalid.add("outside the glasses' video frame", s.line);
    else {
      s.valid = true;
      s.x = static_cast<float>(x / size.width);
      s.y = static_cast<float>(y / size.height);
    }
    raw.samples.push_back(s);
    etg.push_back(static_cast<long>(*f_etg));
  }
  rows.throw_if_errors();
  for (std::size_t k = 0; k < raw.samples.size();) {
    std::size_t end = k;
    while (end < raw.samples.size() && etg[end] == etg[k]) ++end;
    const double n = static_cast<double>(std::max<std::size_t>(end - k, 2));
    for (std::size_t j = k; j < end; ++j)
      raw.samples[j].t = static_cast<double>(etg[j]) / 30.0 + static_cast<double>(j - k) / (30.0 * n);
    k = end;
  }
  std::string counts;
  for (const auto& [name, n] : events) counts += (counts.empty() ? "" : ", ") + name + " " + std::to_string(n);
  report.conversions.push_back("time: frame_etg / 30 s, the k-th of a frame's n samples + k / (30 max(n, 2)) s");
  report.conversions.push_back("x, y: X / " + std::to_string(size.width) + ", Y / " + std::to_string(size.height) +
                               " (pixels of the glasses' video" +
                               (o.frame_size ? ", --frame-size" : ", the default 960x720") + "), origin top-left");
  report.conversions.push_back("events: " + counts + "; Blink, NaN and out-of-frame points are valid = 0");
  return raw;
}

}  // namespace gd
