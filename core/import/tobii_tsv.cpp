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

#include "core/import/data_rows.hpp"
#include "core/import/gaze_import.hpp"
#include "core/util/format.hpp"

namespace gd {

namespace {

enum class Space { screen_px, media_px, normalised };

struct Columns {
  int time = -1, x = -1, y = -1, valid_l = -1, valid_r = -1, sensor = -1;
  int duration = -1;  // a fixation export's GazeEventDuration (ms)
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

// Leaves the reader on the header (the first row with a timestamp column) and returns how many
// metadata rows came before it; `names` receives the header's split names, `meta_screen` the screen
// size a metadata line gives.
// The value of a metadata line "Recording date: 3/12/2012" or "Recording time\t13:13:39:000" whose
// name is `key` (lower case); empty when the line is another.
std::string metadata_value(const CsvRow& row, const std::string& key) {
  std::string line;
  for (auto f : row.fields) line += std::string(f) + " ";
  std::string low;
  for (char ch : line) low += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (low.rfind(key, 0) != 0) return "";
  std::string v = line.substr(key.size());
  const auto start = v.find_first_not_of(": \t");
  return start == std::string::npos ? "" : v.substr(start);
}

long skip_metadata(TableReader& in, const std::string& expected_header, std::vector<ColumnName>& names,
                   std::optional<FrameSize>& meta_screen, std::string& rec_date, std::string& rec_time) {
  const Header first_row(in.row());
  long metadata_rows = 0;
  for (bool more = true; more; more = in.next()) {
    names.clear();
    bool found = false;
    for (auto f : in.row().fields) {
      names.push_back(split_column_name(f));
      found = found || is_time_column(names.back());
    }
    if (found && in.row().fields.size() >= 2) break;
    if (!meta_screen) meta_screen = metadata_size(in.row());
    if (rec_date.empty()) rec_date = metadata_value(in.row(), "recording date");
    if (rec_time.empty()) rec_time = metadata_value(in.row(), "recording time");
    if (++metadata_rows == 500 || in.last())
      refuse_header(in.path(), first_row.line, expected_header, first_row.views, '\t', "", "tobii-tsv");
  }
  return metadata_rows;
}

// The header's columns: the time and its unit, the gaze point and its space, validity, sensor, sizes.
Columns find_columns(const std::vector<ColumnName>& names, const Header& header, const std::string& path,
                     const std::string& expected_header) {
  Columns c;
  c.time = find_split(names, {"recordingtimestamp"});
  if (c.time < 0) c.time = find_split(names, {"recording timestamp"});
  if (c.time < 0) c.time = find_split(names, {"timestamp"});
  const ColumnName& tn = names[static_cast<std::size_t>(c.time)];
  if (tn.unit == "ms")
    c.time_divisor = 1000;
  else if (tn.unit == "us" || tn.unit == "\xce\xbcs" || tn.unit == "\xc2\xb5s")
    c.time_divisor = 1e6;  // Greek mu, micro sign
  else if (tn.unit == "s")
    c.time_divisor = 1;
  else if (!tn.unit.empty())
    throw InputError(path, header.line, header.names[static_cast<std::size_t>(c.time)],
                     "expected a time unit ms, us or s, found '" + tn.unit + "'");
  else
    c.time_divisor = tn.base == "recording timestamp" ? 1e6 : 1000;  // Pro Lab: us; Studio: ms

  struct Candidate {
    Names bx, by, units;
    Space space;
    bool fixations;
  };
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
      c.x = x;
      c.y = y;
      c.space = cand.space;
      c.fixations = cand.fixations;
      if (c.fixations) c.duration = find_split(names, {"gazeeventduration"});
      break;
    }
  }
  if (c.x < 0)
    refuse_header(path, header.line, expected_header, header.views, '\t',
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
  return c;
}

// Why a sample is valid = 0, decided while reading; tallied once the pixels are normalised.
enum class Why { none, eyes, no_point, minus_one };
struct Pending {
  double px, py;
  Why why;
  int best_code = -1;     // Studio: the better eye's validity code (0 certain .. 4 not found); -1 when none
  double duration_s = 0;  // a fixation's
};

// What the rows give besides the samples: their positions in pixels, the sizes the export states
// (the metadata block, else the first data row that has them), and whether a decimal comma was read.
struct RowsRead {
  std::vector<Pending> pending;  // one per sample
  std::optional<FrameSize> screen, media;
  long size_line = 0;       // the row the media size came from
  bool sizes_vary = false;  // the media size changes within the export
  bool comma = false;
};

// The sizes the export states in this row (read from every row, short ones too, until known).
void read_sizes(const Columns& c, const CsvRow& row, RowsRead& got) {
  auto any_field = [&](int col) -> std::string_view {
    return col >= 0 && static_cast<std::size_t>(col) < row.fields.size()
               ? trim(row.fields[static_cast<std::size_t>(col)])
               : "";
  };
  if (!got.media || !got.screen) {
    std::optional<FrameSize> s;
    if (c.screen >= 0) s = parse_frame_size(any_field(c.screen));
    if (!s && c.screen_w >= 0 && c.screen_h >= 0) {
      auto w = parse_int(any_field(c.screen_w)), h = parse_int(any_field(c.screen_h));
      if (w && h && *w > 0 && *h > 0) s = FrameSize{static_cast<int>(*w), static_cast<int>(*h)};
    }
    if (s && !got.screen) got.screen = s;
  }
  if (c.media_w >= 0 && c.media_h >= 0 && !got.sizes_vary) {
    auto w = parse_int(any_field(c.media_w)), h = parse_int(any_field(c.media_h));
    if (w && h && *w > 0 && *h > 0) {
      if (!got.media) {
        got.media = FrameSize{static_cast<int>(*w), static_cast<int>(*h)};
        got.size_line = row.line;
      } else if (*w != got.media->width || *h != got.media->height)
        got.sizes_vary = true;
    }
  }
}

// One pass over the data rows: the samples with their times, their positions still in pixels.
RowsRead read_rows(TableReader& in, const Columns& c, const Header& header, RawGaze& raw, ImportReport& report,
                   std::optional<FrameSize> meta_screen) {
  auto name_of = [&](int col) { return header.names[static_cast<std::size_t>(col)]; };
  const std::string xname = name_of(c.x), yname = name_of(c.y);
  const std::size_t needed =
      static_cast<std::size_t>(std::max({c.time, c.x, c.y, c.valid_l, c.valid_r, c.sensor, c.duration})) + 1;
  RowsRead got;
  got.screen = meta_screen;
  DataRows rows(in, {.count = needed}, report);
  while (rows.next()) {
    if (rows.first()) {
      rows.reserve(raw.samples);
      rows.reserve(got.pending);
    }
    read_sizes(c, rows.row(), got);
    if (!rows.fits()) continue;
    auto field = [&](int col) -> std::string_view { return col >= 0 ? trim(rows.field(col)) : ""; };
    if (c.sensor >= 0 && !field(c.sensor).empty() && field(c.sensor) != "Eye Tracker") {
      report.rejected.add("not an eye-tracker row (Sensor " + describe_field(field(c.sensor)) + ")", rows.line());
      continue;
    }
    RawGazeSample s;
    s.line = rows.line();
    auto t = parse_number(field(c.time), &got.comma);
    if (!t || !std::isfinite(*t)) {
      rows.error(raw.time_column, "expected a finite time, found " + describe_field(field(c.time)));
      continue;
    }
    s.t = *t / c.time_divisor;
    const bool no_point = field(c.x).empty() && field(c.y).empty();
    const bool no_validity = field(c.valid_l).empty() && field(c.valid_r).empty();
    if (no_point && no_validity) {
      report.rejected.add("no gaze data in the row (an event or a gap)", s.line);
      continue;
    }
    // Validity of the eyes, when the export has it.
    bool eye_ok = true;
    int best_code = -1;
    if (c.valid_l >= 0 || c.valid_r >= 0) {
      eye_ok = false;
      bool bad = false;
      for (int col : {c.valid_l, c.valid_r}) {
        if (col < 0 || field(col).empty()) continue;
        std::string_view v = field(col);
        if (c.pro_lab_validity) {
          if (v == "Valid")
            eye_ok = true;
          else if (v != "Invalid") {
            rows.error(name_of(col), "expected Valid or Invalid, found " + describe_field(v));
            bad = true;
          }
        } else {
          auto code = parse_int(v);
          if (!code || *code < 0 || *code > 4) {
            rows.error(name_of(col), "expected a validity code 0..4, found " + describe_field(v));
            bad = true;
          } else {
            best_code = best_code < 0 ? static_cast<int>(*code) : std::min(best_code, static_cast<int>(*code));
            if (*code <= 1) eye_ok = true;
          }
        }
      }
      if (bad) continue;
    }
    std::optional<double> x = field(c.x).empty() ? std::optional<double>(NAN) : parse_number(field(c.x), &got.comma);
    std::optional<double> y = field(c.y).empty() ? std::optional<double>(NAN) : parse_number(field(c.y), &got.comma);
    if (!x || !y) {
      rows.error(!x ? xname : yname, "expected a number (or empty or -1 when not found), found " +
                                         describe_field(!x ? field(c.x) : field(c.y)));
      continue;
    }
    Why why = Why::none;
    if (!eye_ok)
      why = Why::eyes;
    else if (!std::isfinite(*x) || !std::isfinite(*y))
      why = Why::no_point;
    else if (c.space != Space::normalised && (*x == -1 || *y == -1))
      why = Why::minus_one;
    double duration_s = 0;
    if (c.duration >= 0 && !field(c.duration).empty()) {
      auto ms = parse_number(field(c.duration), &got.comma);
      if (!ms || !std::isfinite(*ms) || *ms < 0 || *ms > 3.6e6) {
        rows.error(name_of(c.duration),
                   "expected a duration in ms (0 .. 1 hour), found " + describe_field(field(c.duration)));
        continue;
      }
      duration_s = *ms / 1000.0;
    }
    raw.samples.push_back(s);
    got.pending.push_back({*x, *y, why, best_code, duration_s});
  }
  rows.throw_if_errors();
  return got;
}

// The size that normalises the pixels (none for normalised points) and where it came from, for the
// report: --frame-size, else the export's screen (for screen pixels) or media size.
std::optional<FrameSize> normalising_size(const Columns& c, const RowsRead& got, const GazeReadOptions& o,
                                          const std::string& path, const Header& header, std::string& size_from,
                                          ImportReport& report) {
  if (c.space == Space::normalised) return std::nullopt;
  std::optional<FrameSize> size;
  if (o.frame_size) {
    size = o.frame_size;
    size_from = "--frame-size";
  } else if (c.space == Space::screen_px && got.screen) {
    size = got.screen;
    size_from = "the export's screen size";
  } else if (got.media) {
    size = got.media;
    size_from = "the export's media size (line " + std::to_string(got.size_line) + ")";
  } else if (got.screen) {
    size = got.screen;
    size_from = "the export's screen size";
  } else
    throw InputError(path, header.line, header.names[static_cast<std::size_t>(c.x)],
                     "expected the size that normalises these pixels, found none in the export (no recording "
                     "resolution or media size); give it with --frame-size WxH");
  if (got.sizes_vary && size_from.rfind("the export's media", 0) == 0)
    report.notes.push_back("the media size varies within the export; all pixels were normalised by the first, " +
                           to_string(*size));
  return size;
}

void spread_fixations(const std::vector<Pending>& pending, RawGaze& raw) {
  std::vector<RawGazeSample> out;
  out.reserve(raw.samples.size());
  for (std::size_t i = 0; i < raw.samples.size(); ++i) {
    const RawGazeSample& s = raw.samples[i];
    const double d = pending[i].duration_s;
    const long steps = s.valid && d > 0 ? static_cast<long>(std::ceil(d / fixation_sample_step_s - 1e-9)) : 0;
    for (long k = 0; k <= steps; ++k) {
      RawGazeSample c = s;
      if (steps > 0) c.t = s.t + d * static_cast<double>(k) / static_cast<double>(steps);
      out.push_back(c);
    }
  }
  raw.samples = std::move(out);
}

// Normalises the pending positions and marks the samples valid, or tallies why not.
void classify_samples(const Columns& c, const std::vector<Pending>& pending, const std::optional<FrameSize>& size,
                      RawGaze& raw, ImportReport& report) {
  // Studio's codes: 0 certain, 1 probably, 2 unsure, 3 probably the other eye, 4 not found.
  auto eyes = [&](int code) {
    if (c.pro_lab_validity || code < 0) return std::string(c.pro_lab_validity ? "both eyes Invalid" : "eyes invalid");
    return "validity " + std::to_string(code) + " on both eyes" + (code == 4 ? " (not found)" : " (uncertain)");
  };
  const std::string outside = c.space == Space::screen_px ? "outside the screen" : "outside the media";
  for (std::size_t i = 0; i < raw.samples.size(); ++i) {
    RawGazeSample& s = raw.samples[i];
    const Pending& p = pending[i];
    if (p.why == Why::eyes) {
      report.invalid.add(eyes(p.best_code), s.line);
      continue;
    }
    if (p.why == Why::no_point) {
      report.invalid.add("no gaze point", s.line);
      continue;
    }
    if (p.why == Why::minus_one) {
      report.invalid.add("no gaze point (-1)", s.line);
      continue;
    }
    double nx = p.px, ny = p.py;
    if (size) {
      nx /= size->width;
      ny /= size->height;
    }
    if (nx < 0 || nx > 1 || ny < 0 || ny > 1) {
      report.invalid.add(outside, s.line);
      continue;
    }
    s.valid = true;
    s.x = static_cast<float>(nx);
    s.y = static_cast<float>(ny);
  }
}

}  // namespace

RawGaze read_tobii_tsv_gaze(const std::string& path, const GazeReadOptions& o, ImportReport& report) {
  const std::string expected_header =
      "a tab-separated header with RecordingTimestamp, Timestamp or Recording timestamp and gaze point columns";
  TableOptions options;
  options.delimiter = '\t';
  TableReader in(path, options);
  start_table(in, expected_header);
  std::vector<ColumnName> names;
  std::optional<FrameSize> meta_screen;
  std::string rec_date, rec_time;
  const long metadata_rows = skip_metadata(in, expected_header, names, meta_screen, rec_date, rec_time);
  const Header header(in.row());
  const Columns c = find_columns(names, header, path, expected_header);
  const ColumnName& tn = names[static_cast<std::size_t>(c.time)];

  RawGaze raw;
  raw.device = c.pro_lab_validity || tn.base == "recording timestamp" ? "Tobii (Pro Lab TSV)" : "Tobii (Studio TSV)";
  raw.time_column = header.names[static_cast<std::size_t>(c.time)];
  const RowsRead got = read_rows(in, c, header, raw, report, meta_screen);
  // "Recording time 13:13:39:000 (corresponds to time 0)": the recording's local wall clock.
  raw.clock = clock_from_date_time(rec_date, rec_time);
  std::string size_from;
  const std::optional<FrameSize> size = normalising_size(c, got, o, path, header, size_from, report);
  classify_samples(c, got.pending, size, raw, report);
  if (c.fixations && c.duration >= 0) spread_fixations(got.pending, raw);

  const std::string xname = header.names[static_cast<std::size_t>(c.x)],
                    yname = header.names[static_cast<std::size_t>(c.y)];
  // Counted in lines of the file (blank lines too), as an editor shows them.
  if (metadata_rows > 0)
    report.conversions.push_back("skipped a metadata block of " + std::to_string(header.line - 1) +
                                 " lines before the header (line " + std::to_string(header.line) + ")");
  report.conversions.push_back("time: " + raw.time_column + " / " + shortest(c.time_divisor) + " = s");
  if (c.space == Space::normalised)
    report.conversions.push_back("x, y: " + xname + ", " + yname + " (already normalised, origin top-left)");
  else
    report.conversions.push_back("x, y: " + xname + ", " + yname + " pixels / " + to_string(*size) + " (" + size_from +
                                 "), origin top-left");
  if (c.fixations)
    report.conversions.push_back(
        c.duration >= 0 ? "a fixation export: each fixation at its mapped point over its GazeEventDuration, a sample "
                          "every 20 ms from its start to its end"
                        : "a fixation export without GazeEventDuration: one sample per row, at its start");
  if (c.valid_l >= 0 || c.valid_r >= 0)
    report.conversions.push_back(c.pro_lab_validity
                                     ? "valid = at least one eye Valid and the point inside"
                                     : "valid = at least one eye with validity 0 or 1 and the point inside");
  if (got.comma) report.conversions.push_back("decimal commas read as decimal points");
  return raw;
}

}  // namespace gd
