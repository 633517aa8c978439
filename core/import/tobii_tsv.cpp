// Tobii Studio and Tobii Pro Lab tab-separated exports. A metadata block may precede the header
// ("Recording resolution: 1280 x 1024"); the header is the first line with a timestamp column.
//   Studio:  RecordingTimestamp or Timestamp (ms); GazePointX (ADCSpx) / GazePointX (screen pixels,
//            -1 when not found), or a fixation export's MappedFixationPointX/Y (media pixels);
//            ValidityLeft/Right 0 (certain) .. 4 (eye not found), an eye counts when <= 1;
//            RecordingResolution "1920 x 1080", MediaWidth/MediaHeight.
//   Pro Lab: Recording timestamp (us, or the unit in brackets); Gaze point X/Y or [DACS px] (screen
//            pixels); Validity left/right Valid/Invalid; Recording resolution width/height,
//            Presented Media width/height; Sensor (rows of other sensors are skipped).
// Pixels are normalised by --frame-size, else the export's screen (or media) size; a decimal comma
// is accepted.
#include <cctype>
#include <cmath>

#include "core/import/gaze_import.hpp"
#include "core/util/format.hpp"

namespace gd {

namespace {

enum class Space { screen_px, media_px, normalised };

struct Columns {
  int time = -1, x = -1, y = -1, valid_l = -1, valid_r = -1, sensor = -1;
  int screen = -1, screen_w = -1, screen_h = -1, media_w = -1, media_h = -1;
  double time_divisor = 1000;  // to seconds; a division rounds once (16667 us -> 0.016667 s)
  Space space = Space::screen_px;
  bool pro_lab_validity = false;
  bool fixations = false;
};

// The column whose split name has one of `bases` and, when `units` is not empty, one of `units`.
using Names = std::vector<std::string_view>;

int find_split(const std::vector<ColumnName>& names, const Names& bases, const Names& units = {}) {
  for (std::string_view base : bases)
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i].base != base) continue;
      if (units.empty()) return static_cast<int>(i);
      for (std::string_view u : units)
        if (names[i].unit == u) return static_cast<int>(i);
    }
  return -1;
}

bool is_time_column(const ColumnName& c) {
  return c.base == "recordingtimestamp" || c.base == "timestamp" || c.base == "recording timestamp";
}

// The screen size a metadata line gives: "Recording resolution: 1280 x 1024", or "Screen resolution\t1920x1080".
std::optional<FrameSize> metadata_size(const CsvRow& row) {
  std::string line;
  for (auto f : row.fields) line += std::string(f) + " ";
  std::string low;
  for (char c : line) low += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (low.find("resolution") == std::string::npos) return std::nullopt;
  auto colon = line.find(':');
  std::string value = colon != std::string::npos ? line.substr(colon + 1) : line.substr(low.find("resolution") + 10);
  return parse_frame_size(value);
}

}  // namespace

RawGaze read_tobii_tsv_gaze(const std::string& path, const GazeReadOptions& o, ImportReport& report) {
  const std::string expected_header =
      "a tab-separated header with RecordingTimestamp, Timestamp or Recording timestamp and gaze point columns";
  CsvOptions options;
  options.delimiter = '\t';
  CsvFile csv = read_table(path, options, expected_header);
  const auto& rows = csv.rows();
  // The header: the first row with a timestamp column; the rows before it are metadata.
  std::size_t h = 0;
  std::vector<ColumnName> names;
  std::optional<FrameSize> meta_screen;
  for (; h < rows.size() && h < 500; ++h) {
    names.clear();
    bool found = false;
    for (auto f : rows[h].fields) {
      names.push_back(split_column_name(f));
      found = found || is_time_column(names.back());
    }
    if (found && rows[h].fields.size() >= 2) break;
    if (!meta_screen) meta_screen = metadata_size(rows[h]);
  }
  if (h == rows.size() || h == 500) refuse_header(path, rows[0].line, expected_header, rows[0].fields, '\t', "", "tobii-tsv");
  const auto& header = rows[h].fields;

  Columns c;
  c.time = find_split(names, {"recordingtimestamp"});
  if (c.time < 0) c.time = find_split(names, {"recording timestamp"});
  if (c.time < 0) c.time = find_split(names, {"timestamp"});
  const ColumnName& tn = names[static_cast<std::size_t>(c.time)];
  if (tn.unit == "ms") c.time_divisor = 1000;
  else if (tn.unit == "us" || tn.unit == "\xce\xbcs" || tn.unit == "\xc2\xb5s") c.time_divisor = 1e6;  // Greek mu, micro sign
  else if (tn.unit == "s") c.time_divisor = 1;
  else if (!tn.unit.empty())
    throw InputError(path, rows[h].line, std::string(header[static_cast<std::size_t>(c.time)]),
                     "expected a time unit ms, us or s, found '" + tn.unit + "'");
  else c.time_divisor = tn.base == "recording timestamp" ? 1e6 : 1000;  // Pro Lab: us; Studio: ms

  struct Candidate { Names bx, by, units; Space space; bool fixations; };
  const Candidate candidates[] = {
      {{"gazepointx"}, {"gazepointy"}, {"", "adcspx"}, Space::screen_px, false},
      {{"gaze point x"}, {"gaze point y"}, {"", "dacs px", "dacspx"}, Space::screen_px, false},
      {{"gazepointx", "gaze point x"}, {"gazepointy", "gaze point y"}, {"mcspx", "mcs px"}, Space::media_px, false},
      {{"gaze point x"}, {"gaze point y"}, {"mcsnorm", "mcs norm"}, Space::normalised, false},
      {{"mappedfixationpointx"}, {"mappedfixationpointy"}, {""}, Space::media_px, true},
  };
  for (const auto& cand : candidates) {
    int x = find_split(names, cand.bx, cand.units), y = find_split(names, cand.by, cand.units);
    if (x >= 0 && y >= 0) {
      c.x = x; c.y = y; c.space = cand.space; c.fixations = cand.fixations;
      break;
    }
  }
  if (c.x < 0)
    refuse_header(path, rows[h].line, expected_header, header, '\t',
                  "GazePointX/Y (ADCSpx), Gaze point X/Y [DACS px] or MappedFixationPointX/Y", "tobii-tsv");
  c.valid_l = find_split(names, {"validityleft"});
  c.valid_r = find_split(names, {"validityright"});
  if (c.valid_l < 0 && c.valid_r < 0) {
    c.valid_l = find_split(names, {"validity left"});
    c.valid_r = find_split(names, {"validity right"});
    c.pro_lab_validity = c.valid_l >= 0 || c.valid_r >= 0;
  }
  c.sensor = find_split(names, {"sensor"});
  c.screen = find_split(names, {"recordingresolution"});
  c.screen_w = find_split(names, {"recording resolution width"});
  c.screen_h = find_split(names, {"recording resolution height"});
  c.media_w = find_split(names, {"mediawidth", "presented media width"});
  c.media_h = find_split(names, {"mediaheight", "presented media height"});

  // The sizes the export states: the metadata block, else the first data row that has them.
  std::optional<FrameSize> screen = meta_screen, media;
  long size_line = 0;
  bool sizes_vary = false;
  for (std::size_t r = h + 1; r < rows.size(); ++r) {
    auto field = [&](int col) -> std::string_view {
      return col >= 0 && static_cast<std::size_t>(col) < rows[r].fields.size() ? rows[r].fields[static_cast<std::size_t>(col)] : "";
    };
    std::optional<FrameSize> s;
    if (c.screen >= 0) s = parse_frame_size(field(c.screen));
    if (!s && c.screen_w >= 0 && c.screen_h >= 0) {
      auto w = parse_int(field(c.screen_w)), hh = parse_int(field(c.screen_h));
      if (w && hh && *w > 0 && *hh > 0) s = FrameSize{static_cast<int>(*w), static_cast<int>(*hh)};
    }
    std::optional<FrameSize> m;
    if (c.media_w >= 0 && c.media_h >= 0) {
      auto w = parse_int(field(c.media_w)), hh = parse_int(field(c.media_h));
      if (w && hh && *w > 0 && *hh > 0) m = FrameSize{static_cast<int>(*w), static_cast<int>(*hh)};
    }
    if (s && !screen) screen = s;
    if (m && !media) { media = m; size_line = rows[r].line; }
    if (m && media && (m->width != media->width || m->height != media->height)) sizes_vary = true;
  }
  std::optional<FrameSize> size;
  std::string size_from;
  if (c.space != Space::normalised) {
    if (o.frame_size) { size = o.frame_size; size_from = "--frame-size"; }
    else if (c.space == Space::screen_px && screen) { size = screen; size_from = "the export's screen size"; }
    else if (media) { size = media; size_from = "the export's media size (line " + std::to_string(size_line) + ")"; }
    else if (screen) { size = screen; size_from = "the export's screen size"; }
    else
      throw InputError(path, rows[h].line, std::string(header[static_cast<std::size_t>(c.x)]),
                       "expected the size that normalises these pixels, found none in the export (no recording "
                       "resolution or media size); give it with --frame-size WxH");
    if (sizes_vary && size_from.rfind("the export's media", 0) == 0)
      report.notes.push_back("the media size varies within the export; all pixels were normalised by the first, " + to_string(*size));
  }

  RawGaze raw;
  raw.device = c.pro_lab_validity || tn.base == "recording timestamp" ? "Tobii (Pro Lab TSV)" : "Tobii (Studio TSV)";
  raw.time_column = std::string(trim(header[static_cast<std::size_t>(c.time)]));
  raw.samples.reserve(rows.size() - h);
  const std::string xname(trim(header[static_cast<std::size_t>(c.x)])), yname(trim(header[static_cast<std::size_t>(c.y)]));
  const std::size_t needed = static_cast<std::size_t>(std::max({c.time, c.x, c.y, c.valid_l, c.valid_r, c.sensor})) + 1;
  bool comma = false;
  Problems problems;
  for (std::size_t r = h + 1; r < rows.size(); ++r) {
    const CsvRow& row = rows[r];
    ++report.rows_read;
    if (row.fields.size() < needed) {
      if (r + 1 == rows.size()) report.rejected.add("truncated last row", row.line);
      else problems.error(path, row.line, "", "expected at least " + std::to_string(needed) + " fields, found " + std::to_string(row.fields.size()));
      continue;
    }
    auto field = [&](int col) -> std::string_view { return col >= 0 ? trim(row.fields[static_cast<std::size_t>(col)]) : ""; };
    if (c.sensor >= 0 && !field(c.sensor).empty() && field(c.sensor) != "Eye Tracker") {
      report.rejected.add("not an eye-tracker row (Sensor " + describe_field(field(c.sensor)) + ")", row.line);
      continue;
    }
    RawGazeSample s;
    s.line = row.line;
    auto t = parse_number(field(c.time), &comma);
    if (!t || !std::isfinite(*t)) {
      problems.error(path, row.line, raw.time_column, "expected a finite time, found " + describe_field(field(c.time)));
      continue;
    }
    s.t = *t / c.time_divisor;
    const bool no_point = field(c.x).empty() && field(c.y).empty();
    const bool no_validity = field(c.valid_l).empty() && field(c.valid_r).empty();
    if (no_point && no_validity) {
      report.rejected.add("no gaze data in the row (an event or a gap)", row.line);
      continue;
    }
    // Validity of the eyes, when the export has it.
    bool eye_ok = true;
    if (c.valid_l >= 0 || c.valid_r >= 0) {
      eye_ok = false;
      bool bad = false;
      for (int col : {c.valid_l, c.valid_r}) {
        if (col < 0 || field(col).empty()) continue;
        std::string_view v = field(col);
        if (c.pro_lab_validity) {
          if (v == "Valid") eye_ok = true;
          else if (v != "Invalid") {
            problems.error(path, row.line, std::string(trim(header[static_cast<std::size_t>(col)])),
                           "expected Valid or Invalid, found " + describe_field(v));
            bad = true;
          }
        } else {
          auto code = parse_int(v);
          if (!code || *code < 0 || *code > 4) {
            problems.error(path, row.line, std::string(trim(header[static_cast<std::size_t>(col)])),
                           "expected a validity code 0..4, found " + describe_field(v));
            bad = true;
          } else if (*code <= 1) {
            eye_ok = true;
          }
        }
      }
      if (bad) continue;
    }
    std::optional<double> x = field(c.x).empty() ? std::optional<double>(NAN) : parse_number(field(c.x), &comma);
    std::optional<double> y = field(c.y).empty() ? std::optional<double>(NAN) : parse_number(field(c.y), &comma);
    if (!x || !y) {
      problems.error(path, row.line, !x ? xname : yname,
                     "expected a number (or empty or -1 when not found), found " + describe_field(!x ? field(c.x) : field(c.y)));
      continue;
    }
    if (!eye_ok) report.invalid.add(c.pro_lab_validity ? "both eyes Invalid" : "validity 2..4 on both eyes", row.line);
    else if (!std::isfinite(*x) || !std::isfinite(*y)) report.invalid.add("no gaze point", row.line);
    else if (c.space != Space::normalised && (*x == -1 || *y == -1)) report.invalid.add("no gaze point (-1)", row.line);
    else {
      double nx = *x, ny = *y;
      if (size) { nx /= size->width; ny /= size->height; }
      if (nx < 0 || nx > 1 || ny < 0 || ny > 1) report.invalid.add(c.space == Space::screen_px ? "outside the screen" : "outside the media", row.line);
      else {
        s.valid = true;
        s.x = static_cast<float>(nx);
        s.y = static_cast<float>(ny);
      }
    }
    raw.samples.push_back(s);
  }
  if (problems.has_errors()) throw InputError(problems);
  if (h > 0)
    report.conversions.push_back("skipped a metadata block of " + std::to_string(h) + " lines before the header (line " +
                                 std::to_string(rows[h].line) + ")");
  report.conversions.push_back("time: " + raw.time_column + " / " + shortest(c.time_divisor) + " = s");
  if (c.space == Space::normalised) report.conversions.push_back("x, y: " + xname + ", " + yname + " (already normalised, origin top-left)");
  else
    report.conversions.push_back("x, y: " + xname + ", " + yname + " pixels / " + to_string(*size) + " (" + size_from +
                                 "), origin top-left");
  if (c.fixations) report.conversions.push_back("a fixation export: one sample per row at its mapped fixation point");
  if (c.valid_l >= 0 || c.valid_r >= 0)
    report.conversions.push_back(c.pro_lab_validity ? "valid = at least one eye Valid and the point inside"
                                                    : "valid = at least one eye with validity 0 or 1 and the point inside");
  if (comma) report.conversions.push_back("decimal commas read as decimal points");
  return raw;
}

}  // namespace gd
