#include "views/timeline_view.hpp"

#include <algorithm>
#include <cmath>

#include "core/util/format.hpp"
#include "views/palette.hpp"

namespace gd::ui {

int max_zoom(long frames) {
  int z = 0;
  for (long span = frames; span > kMinZoomSpan; span = (span + 1) / 2) ++z;
  return z;
}

TimelineWindow timeline_window(const AppState& s) {
  const DriveState* d = s.drive();
  if (!d || d->frames <= 0) return {0, -1};
  long n = d->frames;
  long span = n;
  for (int z = 0; z < std::min(s.zoom, max_zoom(n)); ++z) span = (span + 1) / 2;
  span = std::max(1L, span);
  long first = std::clamp(s.cursor - span / 2, 0L, std::max(0L, n - span));
  return {first, std::min(n - 1, first + span - 1)};
}

namespace {

// The smallest of 1, 2, 2.5, 5 x 10^k that is >= x (axis limits and tick steps people read easily).
double nice_ceiling(double x) {
  if (!(x > 0)) return 1;
  double mag = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (x <= m * mag * (1 + 1e-9)) return m * mag;
  return 10 * mag;
}

int decimals_for(double step) { return step >= 1 ? 0 : step >= 0.1 ? 1 : step >= 0.01 ? 2 : 3; }

// Frames [a, b) covered by column `col` of `cols` over the window.
std::pair<long, long> bucket(const TimelineWindow& w, int col, int cols) {
  double span = static_cast<double>(w.last - w.first + 1);
  long a = w.first + static_cast<long>(std::floor(span * col / cols));
  long b = w.first + static_cast<long>(std::floor(span * (col + 1) / cols));
  return {a, std::max(b, a + 1)};
}

int column_of(const TimelineWindow& w, long frame, int cols) {
  double span = static_cast<double>(w.last - w.first + 1);
  return std::clamp(static_cast<int>((frame - w.first) * cols / span), 0, cols - 1);
}

const char32_t kBars[] = {U'▁', U'▂', U'▃', U'▄', U'▅', U'▆', U'▇', U'█'};
const char kAsciiBars[] = "_.-=+*#@";

template <class Get>
void sparkline(Canvas& c, int x0, int y, int cols, const TimelineWindow& w, Get get, float scale, std::int16_t colour,
               int cursor_col) {
  auto put = [&](int col, char32_t ch, Style st) {
    st.reverse = col == cursor_col;
    c.put(x0 + col, y, ch, st);
  };
  for (int col = 0; col < cols; ++col) {
    auto [a, b] = bucket(w, col, cols);
    float v = NAN;
    for (long f = a; f < b && f <= w.last; ++f) {
      float x = get(f);
      if (!std::isnan(x)) v = std::isnan(v) ? x : std::max(v, x);
    }
    if (std::isnan(v)) {
      put(col, c.unicode() ? U'·' : '.', {palette::dark_gray, -1});
      continue;
    }
    int level = scale > 0 ? std::clamp(static_cast<int>(v / scale * 7.99f), 0, 7) : 0;
    put(col, c.unicode() ? kBars[level] : static_cast<char32_t>(kAsciiBars[level]), {colour, -1});
  }
}

float known_max(const std::vector<FrameResult>& r, float FrameResult::*field) {
  float m = 0;
  for (const auto& x : r)
    if (!std::isnan(x.*field)) m = std::max(m, x.*field);
  return m;
}

// One line naming the rows' colours, on the header row from x to x_end, as far as it fits.
void draw_legend(Canvas& c, int x, int y, int x_end, const AppState& s) {
  const bool u = c.unicode(), compared = !s.compare_model.empty();
  const DriveState& d = *s.drive();
  struct Item {
    const char* unicode;
    char ascii;
    std::int16_t colour;
    std::string text;
  };
  std::vector<Item> items;
  // The bad frames' mark on the segments row, first: it is news (docs/review-tui.md, "Bad data").
  if (!d.bad_frames.empty())
    items.push_back({"!", '!', palette::vermillion,
                     std::to_string(d.bad_frames.size()) + (d.bad_frames.size() == 1 ? " bad frame" : " bad frames")});
  items.push_back({"━", 'h', palette::sky_blue, "human"});
  if (compared) {
    items.push_back({"━", 'p', palette::vermillion, "A " + d.model_name});
    items.push_back({"━", 'b', palette::blue, "B " + s.compare_model});
  } else {
    items.push_back({"━", 'p', palette::vermillion, "predicted"});
    items.push_back({"▇", '#', palette::blue, "MC var"});
  }
  items.push_back({"▇", '#', palette::bluish_green, "KL"});
  items.push_back({"▀", 'O', palette::orange, "overtake"});
  items.push_back({"▄", 'X', palette::reddish_purple, "exclude"});
  for (const Item& it : items) {
    const int w = 2 + display_width(it.text);
    if (x + w > x_end) break;
    if (u)
      c.text(x, y, it.unicode, {it.colour, -1});
    else
      c.put(x, y, static_cast<char32_t>(it.ascii), {});
    x += 2 + c.text(x + 2, y, it.text, {palette::mid_gray, -1}) + 2;
  }
}

}  // namespace

void draw_timeline(Canvas& c, Rect r, const AppState& s) {
  const DriveState* d = s.drive();
  if (!d || r.h < 4 || r.w < kTimelineMargin + 10) return;
  Style label{palette::mid_gray, -1};
  const int x0 = r.x + kTimelineMargin, cols = r.w - kTimelineMargin;
  TimelineWindow w = timeline_window(s);
  if (w.last < w.first) return;
  auto frame_time = [&](long f) { return d->t.empty() ? f / d->fps : d->t[static_cast<std::size_t>(f)]; };
  const int cursor_col = s.cursor >= w.first && s.cursor <= w.last ? column_of(w, s.cursor, cols) : -1;
  // Cells of the cursor's column are drawn in reverse video: legible in every palette.
  auto put = [&](int col, int y, char32_t ch, Style st) {
    st.reverse = col == cursor_col;
    c.put(x0 + col, y, ch, st);
  };

  // Header.
  std::string head = "timeline  frames " + std::to_string(w.first) + "-" + std::to_string(w.last) +
                     (w.first == 0 && w.last == d->frames - 1
                          ? " (whole drive)"
                          : " (zoom " + std::to_string(1L << std::min(s.zoom, max_zoom(d->frames))) + "x)");
  const int head_w = c.text(r.x, r.y, head, {palette::light_gray, -1, true});
  draw_legend(c, r.x + head_w + 3, r.y, r.x + r.w, s);

  // Steering: rows of braille (2 x 4 dots per cell), human in sky blue, model A's prediction in
  // vermillion, model B's (when compared) in blue; a cell two of them share is white.
  const bool compared = !s.compare_model.empty();
  const int plot_rows = std::max(1, r.h - 5 - (compared ? 1 : 0));
  const int dot_rows = plot_rows * 4, dot_cols = cols * 2;
  float range = 0;
  for (long f = w.first; f <= w.last; ++f) {
    range = std::max(range, std::abs(d->steering[static_cast<std::size_t>(f)]));
    if (d->results.empty()) continue;
    const FrameResult& res = d->results[static_cast<std::size_t>(f)];
    for (float p : {res.predicted, res.b.predicted})
      if (!std::isnan(p)) range = std::max(range, std::abs(p));
  }
  range = static_cast<float>(nice_ceiling(range));
  std::vector<std::uint8_t> human(static_cast<std::size_t>(cols * plot_rows), 0), pred(human.size(), 0),
      pred_b(human.size(), 0);
  auto dot_bit = [](int dx, int dy) {  // braille dot numbering
    static const std::uint8_t bits[2][4] = {{0x01, 0x02, 0x04, 0x40}, {0x08, 0x10, 0x20, 0x80}};
    return bits[dx][dy];
  };
  auto plot = [&](std::vector<std::uint8_t>& grid, auto get) {
    int prev = -1;
    for (int dc = 0; dc < dot_cols; ++dc) {
      auto [a, b] = bucket(w, dc, dot_cols);
      double sum = 0;
      int k = 0;
      for (long f = a; f < b && f <= w.last; ++f) {
        float v = get(f);
        if (!std::isnan(v)) {
          sum += v;
          ++k;
        }
      }
      if (k == 0) {
        prev = -1;
        continue;
      }
      double v = sum / k;
      int row = std::clamp(static_cast<int>(std::lround((range - v) / (2 * range) * (dot_rows - 1))), 0, dot_rows - 1);
      int lo = prev < 0 ? row : std::min(prev, row), hi = prev < 0 ? row : std::max(prev, row);
      for (int y = lo; y <= hi; ++y) grid[static_cast<std::size_t>((y / 4) * cols + dc / 2)] |= dot_bit(dc % 2, y % 4);
      prev = row;
    }
  };
  plot(human, [&](long f) { return d->steering[static_cast<std::size_t>(f)]; });
  if (!d->results.empty()) plot(pred, [&](long f) { return d->results[static_cast<std::size_t>(f)].predicted; });
  if (!d->results.empty() && compared)
    plot(pred_b, [&](long f) { return d->results[static_cast<std::size_t>(f)].b.predicted; });
  for (int row = 0; row < plot_rows; ++row) {
    int y = r.y + 1 + row;
    for (int col = 0; col < cols; ++col) {
      const std::size_t i = static_cast<std::size_t>(row * cols + col);
      const std::uint8_t h = human[i], p = pred[i], b = pred_b[i];
      if (!(h | p | b)) {
        if (row == plot_rows / 2 && plot_rows > 1)
          put(col, y, c.unicode() ? U'┄' : '-', {palette::dark_gray, -1});
        else if (col == cursor_col)
          put(col, y, U' ', {});
        continue;
      }
      const int sources = (h ? 1 : 0) + (p ? 1 : 0) + (b ? 1 : 0);
      std::int16_t colour = sources > 1 ? palette::white
                            : h         ? palette::sky_blue
                            : p         ? palette::vermillion
                                        : palette::blue;
      char32_t ch = c.unicode() ? static_cast<char32_t>(0x2800 + (h | p | b))
                                : (sources > 1 ? '*'
                                   : h         ? 'h'
                                   : p         ? 'p'
                                               : 'b');
      put(col, y, ch, {colour, -1});
    }
  }
  c.text(r.x, r.y + 1, "+" + fixed(range, decimals_for(range)), label, kTimelineMargin - 1);
  c.text(r.x, r.y + plot_rows / 2 + (plot_rows > 1 ? 1 : 0), "steer", {palette::sky_blue, -1}, kTimelineMargin - 1);
  if (plot_rows > 1) c.text(r.x, r.y + plot_rows, "-" + fixed(range, decimals_for(range)), label, kTimelineMargin - 1);

  int y = r.y + 1 + plot_rows;
  float var_max = known_max(d->results, &FrameResult::mc_var), kl_max = known_max(d->results, &FrameResult::kl_est);
  for (const auto& x : d->results)
    if (!std::isnan(x.b.mc_var)) var_max = std::max(var_max, x.b.mc_var);  // one scale: A and B compare
  if (y < r.y + r.h - 2) {
    c.text(r.x, y, compared ? "var A" : "var", {compared ? palette::vermillion : palette::blue, -1},
           kTimelineMargin - 1);
    sparkline(
        c, x0, y, cols, w,
        [&](long f) { return d->results.empty() ? NAN : d->results[static_cast<std::size_t>(f)].mc_var; }, var_max,
        compared ? palette::vermillion : palette::blue, cursor_col);
    ++y;
  }
  if (compared && y < r.y + r.h - 2) {
    c.text(r.x, y, "var B", {palette::blue, -1}, kTimelineMargin - 1);
    sparkline(
        c, x0, y, cols, w,
        [&](long f) { return d->results.empty() ? NAN : d->results[static_cast<std::size_t>(f)].b.mc_var; }, var_max,
        palette::blue, cursor_col);
    ++y;
  }
  if (y < r.y + r.h - 2) {
    c.text(r.x, y, "KL", {palette::bluish_green, -1}, kTimelineMargin - 1);
    sparkline(
        c, x0, y, cols, w,
        [&](long f) { return d->results.empty() ? NAN : d->results[static_cast<std::size_t>(f)].kl_est; }, kl_max,
        palette::bluish_green, cursor_col);
    ++y;
  }
  // Segments: overtake on the upper half of the cell, exclude on the lower.
  c.text(r.x, y, "segs", {palette::orange, -1}, kTimelineMargin - 1);
  long pa = s.pending_mark ? std::min(*s.pending_mark, s.cursor) : -1,
       pb = s.pending_mark ? std::max(*s.pending_mark, s.cursor) : -2;
  for (int col = 0; col < cols; ++col) {
    auto [a, b] = bucket(w, col, cols);
    bool ot = false, ex = false, pend = false;
    for (const auto& seg : d->segments)
      if (seg.start < b && a < seg.end) (seg.kind == SegmentKind::overtake ? ot : ex) = true;
    pend = a <= pb && pa < b;
    auto bad = d->bad_frames.lower_bound(a);
    if (bad != d->bad_frames.end() && bad->first < b) {  // a bad frame in this column: its own mark
      put(col, y, '!', c.colors() >= 256 ? Style{palette::white, palette::vermillion, true} : Style{});
      continue;
    }
    std::int16_t top = ot ? palette::orange : -1, bottom = ex ? palette::reddish_purple : -1;
    if (c.unicode() && c.colors() >= 256) {
      if (pend)
        put(col, y, U'░', {palette::orange, bottom});
      else if (ot || ex)
        put(col, y, U'▀', {top == -1 ? palette::panel_bg : top, bottom == -1 ? palette::panel_bg : bottom});
      else
        put(col, y, U' ', {-1, palette::panel_bg});
    } else {
      put(col, y, pend ? '~' : ot && ex ? '#' : ot ? 'O' : ex ? 'X' : '.', {});
    }
  }
  ++y;
  // Time axis with ticks every ~12 columns, and the cursor: a mark in an empty cell, or, on a tick's
  // label, that character highlighted (the mark would hide a digit: at frame 100, "10" read "▲0").
  if (y < r.y + r.h) {
    c.text(r.x, y, "t [s]", label, kTimelineMargin - 1);
    std::vector<char32_t> axis(static_cast<std::size_t>(cols), U' ');
    const double t0 = frame_time(w.first), t1 = frame_time(w.last);
    const double step = nice_ceiling((t1 - t0) / std::max(1, cols / 12));
    const double per_col = (t1 - t0) / std::max(1, cols - 1);
    for (double tick = std::ceil(t0 / step) * step; tick <= t1 + 1e-9 && per_col > 0; tick += step) {
      int col = static_cast<int>(std::lround((tick - t0) / per_col));
      std::string text = fixed(tick, decimals_for(step));
      if (col < 0 || col + 1 + static_cast<int>(text.size()) > cols) continue;
      axis[static_cast<std::size_t>(col)] = c.unicode() ? U'╵' : '\'';
      for (std::size_t i = 0; i < text.size(); ++i)
        axis[static_cast<std::size_t>(col) + 1 + i] = static_cast<char32_t>(text[i]);
    }
    for (int col = 0; col < cols; ++col) {
      const char32_t ch = axis[static_cast<std::size_t>(col)];
      if (col != cursor_col)
        c.put(x0 + col, y, ch, label);
      else if (ch == U' ')
        c.put(x0 + col, y, c.unicode() ? U'▲' : '^', {palette::yellow, -1, true});
      else
        c.put(x0 + col, y, ch, {palette::black, palette::yellow, true});
    }
  }
}

std::optional<long> timeline_frame_at(Rect r, const AppState& s, int x) {
  const int cols = r.w - kTimelineMargin;
  int col = x - (r.x + kTimelineMargin);
  if (col < 0 || col >= cols || !s.drive()) return std::nullopt;
  TimelineWindow w = timeline_window(s);
  if (w.last < w.first) return std::nullopt;
  return std::clamp(bucket(w, col, cols).first, w.first, w.last);
}

}  // namespace gd::ui
