#include "views/panels.hpp"

#include <algorithm>
#include <cmath>

#include "core/util/format.hpp"
#include "views/commands.hpp"
#include "views/palette.hpp"
#include "views/screen.hpp"

namespace gd::ui {

namespace {

const Style kLabel{palette::mid_gray, -1};
const Style kValue{palette::white, -1};
const Style kHead{palette::light_gray, -1, true};

std::string num(float v, int decimals) { return std::isnan(v) ? "n/a" : fixed(v, decimals); }

std::string signed_num(float v, int decimals) {
  if (std::isnan(v)) return "n/a";
  return (v >= 0 ? "+" : "") + fixed(v, decimals);
}

// "label ........ value" rows. A compact panel (shorter than kStatsRows, as at 80x24) leaves out
// the blank rows, the section heads and the details (MC mean, drop rate, networks) so that the
// gaze statistics and the segment under the cursor still fit.
struct Rows {
  Canvas& c;
  Rect r;
  int y;
  bool compact = false;
  bool done() const { return y >= r.y + r.h; }
  bool full() const { return !compact; }
  void head(const std::string& text) {
    if (!done()) c.text(r.x, y++, text, kHead, r.w);
  }
  void section(const std::string& text) {
    if (!compact) head(text);
  }
  void row(const std::string& label, const std::string& value, Style vs = kValue, const std::string& note = "") {
    if (done()) return;
    c.text(r.x + 1, y, label, kLabel, r.w - 1);
    int x = r.x + 15;
    x += c.text(x, y, value, value == "n/a" ? kLabel : vs, r.w - 15);
    if (!note.empty()) c.text(x + 1, y, note, kLabel, r.x + r.w - x - 1);
    ++y;
  }
  void blank() {
    if (!compact) ++y;
  }
};

const char* network_name(int n) { return n == 0 ? "follow" : n == 1 ? "overtake" : "?"; }

}  // namespace

void draw_title_bar(Canvas& c, Rect r, const AppState& s) {
  Style bar{palette::white, palette::blue, true};
  c.fill(r, U' ', bar);
  const DriveState* d = s.drive();
  std::string t = " gazedrop";
  if (d) {
    t += "  " + d->name;
    // Which of the open drives (the drive list is hidden on small terminals).
    if (s.drives.size() > 1) t += " (" + std::to_string(s.active + 1) + "/" + std::to_string(s.drives.size()) + ")";
    t += "  " + d->track + " (" + d->split + ")";
    if (!d->open_error.empty())
      t += "  [cannot be opened]";
    else if (!d->editable)
      t += "  [read-only]";
    if (d->unsaved_edits > 0) t += "  [+]";
  }
  c.text(r.x, r.y, t, bar, r.w);
  std::string right = d && !d->model_name.empty() ? "model " + d->model_name + " " : "no model ";
  if (d && !s.compare_model.empty()) right = "A " + d->model_name + "  B " + s.compare_model + " ";
  c.text(r.x + std::max(0, r.w - display_width(right)), r.y, right, bar);
}

namespace {

// Model A's and B's numbers side by side: "label  A-value  B-value".
void pair_row(Rows& rows, const std::string& label, const std::string& a, const std::string& b, Style sa, Style sb) {
  if (rows.done()) return;
  Canvas& c = rows.c;
  const Rect& r = rows.r;
  auto muted = [](const std::string& v) { return v == "n/a" || v == "..."; };
  c.text(r.x + 1, rows.y, label, kLabel, 13);
  c.text(r.x + 15, rows.y, a, muted(a) ? kLabel : sa, 8);
  c.text(r.x + 24, rows.y, b, muted(b) ? kLabel : sb, std::max(0, r.w - 24));
  ++rows.y;
}

// The steering and MC rows of a comparison: A (the current model) and B, their difference.
void draw_compare_rows(Canvas& c, Rows& rows, const AppState& s, const FrameResult& res, float human) {
  const Rect& r = rows.r;
  const Style a{palette::vermillion, -1}, b{palette::blue, -1};
  rows.section("Steering [deg]");
  if (!rows.done()) {
    c.text(r.x + 15, rows.y, "A", {palette::vermillion, -1, true});
    c.text(r.x + 24, rows.y, "B", {palette::blue, -1, true});
    c.text(r.x + 1, rows.y, "human " + signed_num(human, 2), {palette::sky_blue, -1}, 13);
    ++rows.y;
  }
  pair_row(rows, "predicted", signed_num(res.predicted, 2), signed_num(res.b.predicted, 2), a, b);
  if (rows.full())
    pair_row(rows, "network", std::isnan(res.predicted) ? "n/a" : network_name(res.network),
             std::isnan(res.b.predicted) ? "n/a" : network_name(res.b.network), kValue, kValue);
  pair_row(rows, "error", std::isnan(res.predicted) ? "n/a" : fixed(std::abs(res.predicted - human), 2),
           std::isnan(res.b.predicted) ? "n/a" : fixed(std::abs(res.b.predicted - human), 2), kValue, kValue);
  rows.row("A - B", signed_num(res.diff(), 2), {palette::yellow, -1});
  const int T = res.mc_T > 0 ? res.mc_T : res.b.mc_T;
  rows.section("MC dropout" + (T > 0 ? " (T=" + std::to_string(T) + ")" : std::string()));
  auto mc = [](float v, bool computing, int decimals, bool sign) {
    return computing && std::isnan(v) ? std::string("...") : sign ? signed_num(v, decimals) : num(v, decimals);
  };
  const bool ca = s.frame.mc_computing, cb = s.frame.mc_b_computing;
  if (rows.full()) pair_row(rows, "mean", mc(res.mc_mean, ca, 2, true), mc(res.b.mc_mean, cb, 2, true), kValue, kValue);
  pair_row(rows, c.unicode() ? "var [deg²]" : "var [deg^2]", mc(res.mc_var, ca, 3, false),
           mc(res.b.mc_var, cb, 3, false), a, b);
  if (rows.full()) pair_row(rows, "drop rate", num(res.drop_rate, 2), num(res.b.drop_rate, 2), kValue, kValue);
}

}  // namespace

void draw_stats_panel(Canvas& c, Rect r, const AppState& s) {
  const DriveState* d = s.drive();
  if (!d || r.empty()) return;
  Rows rows{c, r, r.y, r.h < kStatsRows};
  if (d->frames == 0) {  // a drive that could not be opened (or an empty one): nothing per frame
    rows.head(d->open_error.empty() ? "no frames" : "cannot be opened");
    if (!d->open_error.empty()) c.text(r.x + 1, rows.y, d->open_error, {palette::vermillion, -1}, r.w - 1);
    return;
  }
  long f = s.cursor;
  FrameResult res = d->results.empty() ? FrameResult{} : d->results[static_cast<std::size_t>(f)];
  double t = d->t.empty() ? 0.0 : d->t[static_cast<std::size_t>(f)];
  rows.head("Frame " + std::to_string(f) + " / " + std::to_string(d->frames - 1) + "   t " + fixed(t, 2) + " s");
  float human = d->steering[static_cast<std::size_t>(f)];
  const bool compared = !s.compare_model.empty();
  if (compared) {
    draw_compare_rows(c, rows, s, res, human);
  } else {
    rows.blank();
    rows.section("Steering [deg]");
    rows.row("human", signed_num(human, 2), {palette::sky_blue, -1});
    // "(overtake net)", or "(overtake)" where the panel is narrow.
    const std::string net = network_name(res.network);
    const bool room = r.w >= 15 + 6 + 1 + static_cast<int>(net.size()) + 6;
    rows.row("predicted", signed_num(res.predicted, 2), {palette::vermillion, -1},
             std::isnan(res.predicted) ? "" : "(" + net + (room ? " net)" : ")"));
    rows.row("error", std::isnan(res.predicted) ? "n/a" : fixed(std::abs(res.predicted - human), 2));
    rows.blank();
    std::string mc_head = "MC dropout" + (res.mc_T > 0 ? " (T=" + std::to_string(res.mc_T) + ")" : std::string());
    rows.section(mc_head);
    if (s.frame.mc_computing && std::isnan(res.mc_var)) {
      if (rows.full()) rows.row("mean", "computing...", kLabel);
      rows.row(rows.full() ? "variance" : "MC variance", "computing...", kLabel);
    } else {
      if (rows.full()) rows.row("mean", signed_num(res.mc_mean, 2));
      rows.row(rows.full() ? "variance" : "MC variance", num(res.mc_var, 3), {palette::blue, -1},
               std::isnan(res.mc_var) ? ""
               : c.unicode()          ? "deg²"
                                      : "deg^2");
    }
    if (rows.full()) rows.row("drop rate", num(res.drop_rate, 2));
  }
  rows.blank();
  if (!rows.done()) {
    c.text(r.x, rows.y, "Gaze vs real", kHead, r.w);
    c.text(r.x + 15, rows.y, "KL", kHead);
    c.text(r.x + 23, rows.y, "CC", kHead);
    ++rows.y;
  }
  auto gaze_row = [&](const std::string& name, float kl, float cc, Style st) {
    if (rows.done()) return;
    c.text(r.x + 1, rows.y, name, kLabel, 13);
    c.text(r.x + 15, rows.y, num(kl, 2), std::isnan(kl) ? kLabel : st, 7);
    c.text(r.x + 23, rows.y, num(cc, 2), std::isnan(cc) ? kLabel : st, 7);
    ++rows.y;
  };
  gaze_row("estimated", res.kl_est, res.cc_est, {palette::bluish_green, -1});
  gaze_row("centre blob", res.kl_blob, res.cc_blob, kValue);
  rows.blank();
  auto seg = segment_at(d->segments, f);
  rows.row("segment", seg ? to_string(*seg) : "none",
           seg ? Style{seg->kind == SegmentKind::overtake ? palette::orange : palette::reddish_purple, -1} : kLabel);
  if (s.pending_mark)
    rows.row("pending", "start " + std::to_string(*s.pending_mark), {palette::orange, -1}, "(o / X commit)");
}

void draw_drive_list(Canvas& c, Rect r, const AppState& s) {
  if (r.empty() || s.drives.size() < 2) return;
  c.text(r.x, r.y, "Drives (" + std::to_string(s.drives.size()) + ")", kHead, r.w);
  int rows = r.h - 1;
  int first = std::clamp(s.active - rows / 2, 0, std::max(0, static_cast<int>(s.drives.size()) - rows));
  for (int i = 0; i < rows && first + i < static_cast<int>(s.drives.size()); ++i) {
    const DriveState& d = s.drives[static_cast<std::size_t>(first + i)];
    bool active = first + i == s.active;
    // A drive that could not be opened is greyed (Tab to it shows why on the status line).
    const bool unopened = !d.open_error.empty();
    Style st = active     ? Style{unopened ? palette::dark_gray : palette::black, palette::light_gray}
               : unopened ? Style{palette::dark_gray, -1}
                          : kValue;
    long overtakes = std::count_if(d.segments.begin(), d.segments.end(),
                                   [](const Segment& x) { return x.kind == SegmentKind::overtake; });
    auto pad = [](std::string x, std::size_t n) {
      x.resize(std::max(x.size() + 1, n), ' ');
      return x;
    };
    std::string line = pad(std::string(active ? ">" : " ") + d.name, 10) + pad(d.split, 8) +
                       (unopened ? std::string("cannot be opened")
                                 : pad(std::to_string(d.frames) + " fr", 8) + std::to_string(overtakes) + " ot");
    int y = r.y + 1 + i;
    c.fill({r.x, y, r.w, 1}, U' ', st);
    c.text(r.x, y, line, st, r.w - 2);
    if (d.unsaved_edits > 0) c.text(r.x + r.w - 2, y, c.unicode() ? "●" : "*", {palette::orange, st.bg});
  }
}

void draw_jobs_panel(Canvas& c, Rect r, const AppState& s) {
  if (r.empty() || s.jobs.empty()) return;
  int y = r.y;
  c.text(r.x, y++, "Jobs", kHead, r.w);
  for (const auto& j : s.jobs) {
    if (y >= r.y + r.h) break;
    int bar_w = std::max(4, r.w - 16);
    int filled = static_cast<int>(std::lround(std::clamp(j.fraction, 0.0, 1.0) * bar_w));
    c.text(r.x + 1, y, j.name, j.failed ? Style{palette::vermillion, -1} : kLabel, 12);
    for (int i = 0; i < bar_w; ++i)
      c.put(r.x + 14 + i, y, c.unicode() ? (i < filled ? U'█' : U'░') : (i < filled ? '#' : '.'),
            {j.failed ? palette::vermillion : palette::blue, -1});
    ++y;
    if (y < r.y + r.h && !j.detail.empty()) c.text(r.x + 2, y++, j.detail, kLabel, r.w - 2);
  }
}

void draw_status_bar(Canvas& c, Rect r, const AppState& s) {
  Style bar{palette::light_gray, palette::dark_gray};
  c.fill(r, U' ', bar);
  if (s.mode == Mode::command) {
    int x = r.x + c.text(r.x, r.y, ":" + s.command_line, {palette::white, palette::dark_gray}, r.w - 1);
    c.put(x, r.y, U' ', {palette::dark_gray, palette::white});  // the cursor
    return;
  }
  const char* mode = s.mode == Mode::help           ? " HELP "
                     : s.mode == Mode::confirm_quit ? " QUIT? "
                     : s.mode == Mode::list         ? " LIST "
                     : s.playing                    ? " PLAY "
                                                    : " NORMAL ";
  int x = r.x + c.text(r.x, r.y, mode, {palette::black, s.playing ? palette::orange : palette::sky_blue, true});
  long unsaved = 0;
  for (const auto& d : s.drives) unsaved += d.unsaved_edits;
  if (unsaved > 0)
    x += c.text(x, r.y, " [+] " + std::to_string(unsaved) + " unsaved ", {palette::orange, palette::dark_gray, true});
  if (s.playing) x += c.text(x, r.y, " x" + fixed(s.play_speed, s.play_speed < 1 ? 2 : 1) + " ", bar);
  if (!s.count.empty()) x += c.text(x, r.y, " " + s.count + " ", bar);
  c.text(x + 1, r.y, s.message, s.message_is_error ? Style{palette::white, palette::vermillion, true} : bar,
         r.x + r.w - x - 1);
}

void draw_hint_line(Canvas& c, Rect r, const Keymap& keys) {
  struct Hint {
    Action a;
    const char* label;
  };
  static const Hint hints[] = {{Action::step_forward, "step"},
                               {Action::play_pause, "play"},
                               {Action::mark_start, "mark"},
                               {Action::commit_overtake, "overtake"},
                               {Action::delete_segment, "delete"},
                               {Action::undo, "undo"},
                               {Action::export_frame, "export"},
                               {Action::help, "help"},
                               {Action::quit, "quit"}};
  int x = r.x;
  for (const auto& h : hints) {
    auto k = keys.keys_for(h.a);
    if (k.empty()) continue;
    std::string key = key_name(k.front());
    if (x + display_width(key) + display_width(h.label) + 3 > r.x + r.w) break;
    x += c.text(x, r.y, key, {palette::yellow, -1, true});
    x += c.text(x, r.y, std::string(" ") + h.label + "  ", kLabel);
  }
  if (x + 8 < r.x + r.w) c.text(x, r.y, ":w save", kLabel);
}

void draw_retrain_panel(Canvas& c, Rect r, const AppState& s) {
  const RetrainView& v = s.retrain;
  if (r.empty() || !v.visible) return;
  int y = r.y;
  bool bad = v.phase == "failed";
  c.text(r.x, y++, "Retrain " + v.out + "  " + v.phase, bad ? Style{palette::vermillion, -1, true} : kHead, r.w);
  if (y >= r.y + r.h) return;
  // Progress bar, then the percentage and the ETA: the bar gives way, so that the ETA is never cut
  // (a 33-column panel at 80 or 100 columns).
  const bool eta = v.phase == "training" && std::isfinite(v.eta_s);
  const std::string tail = fixed(100 * v.fraction, 0) + "%" + (eta ? " ETA " + format_duration(v.eta_s) : "");
  int bar_w = std::max(4, r.w - 3 - display_width(tail));
  int filled = static_cast<int>(std::lround(std::clamp(v.fraction, 0.0, 1.0) * bar_w));
  for (int i = 0; i < bar_w; ++i)
    c.put(r.x + 1 + i, y, c.unicode() ? (i < filled ? U'█' : U'░') : (i < filled ? '#' : '.'),
          {bad ? palette::vermillion : palette::orange, -1});
  c.text(r.x + 2 + bar_w, y++, tail, kLabel, r.x + r.w - (r.x + 2 + bar_w));
  if (y >= r.y + r.h) return;
  if (v.phase == "training" && !v.network.empty())
    c.text(r.x + 1, y++,
           v.network + " epoch " + std::to_string(v.epoch) + "/" + std::to_string(v.epochs) + " step " +
               std::to_string(v.step) + "/" + std::to_string(v.steps) + " loss " + num(static_cast<float>(v.loss), 4),
           kValue, r.w - 1);
  else if (!v.message.empty())
    c.text(r.x + 1, y++, v.message, bad ? Style{palette::vermillion, -1} : kValue, r.w - 1);
  else
    ++y;
  // Loss and validation MAE per epoch as sparklines, one pair of rows per network: the follow and the
  // overtake networks train one after the other, on different frames, at different scales.
  auto spark = [&](const std::string& name, const char* label, const std::vector<float>& xs, std::int16_t colour) {
    if (y >= r.y + r.h) return;
    c.text(r.x + 1, y, name, kHead, 9);
    c.text(r.x + 10, y, label, kLabel, 5);
    float mx = 0;
    for (float x : xs) mx = std::max(mx, x);
    static const char32_t bars[] = {U'▁', U'▂', U'▃', U'▄', U'▅', U'▆', U'▇', U'█'};
    const int x0 = r.x + 15;
    int n = std::clamp<int>(static_cast<int>(xs.size()), 0, std::max(0, r.x + r.w - x0 - 7));
    for (int i = 0; i < n; ++i) {
      float x = xs[xs.size() - static_cast<std::size_t>(n) + static_cast<std::size_t>(i)];
      int lvl = mx > 0 && !std::isnan(x) ? std::clamp(static_cast<int>(x / mx * 7.99f), 0, 7) : 0;
      c.put(x0 + i, y, c.unicode() ? bars[lvl] : static_cast<char32_t>("_.-=+*#@"[lvl]), {colour, -1});
    }
    if (!xs.empty()) c.text(x0 + n + 1, y, num(xs.back(), 4), kLabel);
    ++y;
  };
  for (const auto& net : v.series) {
    spark(net.network, "loss", net.losses, palette::orange);
    spark("", "MAE", net.maes, palette::vermillion);
  }
  for (std::size_t k = v.series.size(); k < 2; ++k) y += 2;  // the rows of a network still to come
  if (y < r.y + r.h) {
    c.text(r.x + 1, y, "val MAE", kLabel);
    c.text(r.x + 13, y, "seen", kHead);
    c.text(r.x + 22, y, "unseen", kHead);
    ++y;
  }
  auto row = [&](const char* name, double seen, double unseen) {
    if (y >= r.y + r.h) return;
    c.text(r.x + 1, y, name, kLabel);
    c.text(r.x + 13, y, num(static_cast<float>(seen), 4), std::isnan(seen) ? kLabel : kValue);
    c.text(r.x + 22, y, num(static_cast<float>(unseen), 4), std::isnan(unseen) ? kLabel : kValue);
    ++y;
  };
  row("before", v.before_seen, v.before_unseen);
  row("after", v.after_seen, v.after_unseen);
}

void draw_list_overlay(Canvas& c, Rect r, const AppState& s) {
  const FrameList& l = s.list;
  int w = std::min(r.w - 4, 72), h = std::min(r.h - 2, static_cast<int>(l.lines.size()) + 3);
  h = std::max(h, 4);
  Rect box{r.x + (r.w - w) / 2, r.y + (r.h - h) / 2, w, h};
  Style bg{palette::white, palette::panel_bg};
  c.fill(box, U' ', bg);
  c.box(box, {palette::sky_blue, palette::panel_bg}, l.title + " - Enter jumps, Esc closes");
  int rows = h - 2;
  int first = std::clamp(l.selected - rows / 2, 0, std::max(0, static_cast<int>(l.lines.size()) - rows));
  if (l.lines.empty()) c.text(box.x + 2, box.y + 1, "nothing to list yet (the MC job fills it in)", bg, box.w - 4);
  for (int i = 0; i < rows && first + i < static_cast<int>(l.lines.size()); ++i) {
    bool sel = first + i == l.selected;
    Style st = sel ? Style{palette::black, palette::light_gray} : bg;
    c.fill({box.x + 1, box.y + 1 + i, box.w - 2, 1}, U' ', st);
    c.text(box.x + 2, box.y + 1 + i, l.lines[static_cast<std::size_t>(first + i)], st, box.w - 4);
  }
}

std::vector<std::string> help_lines(const Keymap& keys) {
  std::vector<std::string> lines;
  for (const auto& a : action_table()) {
    std::string k;
    for (int key : keys.keys_for(a.action)) k += (k.empty() ? "" : " ") + key_name(key);
    if (k.empty()) k = "(unbound)";
    k.resize(std::max<std::size_t>(k.size() + 1, 14), ' ');
    lines.push_back(k + a.help);
  }
  lines.push_back("");
  lines.push_back("Counts go with motions: 25l, 42G, 2], 3f. Mouse: click the timeline, wheel steps.");
  lines.push_back("Commands (Tab completes):");
  // The command table's items, as many to a line as fit the overlay's widest text (82 columns).
  constexpr std::size_t kWidth = 82;
  std::string line;
  for (const auto& item : command_help_items()) {
    if (!line.empty() && line.size() + 2 + item.size() > kWidth) {
      lines.push_back(line);
      line.clear();
    }
    line += "  " + item;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

void draw_help_overlay(Canvas& c, Rect r, const AppState& s, const Keymap& keys) {
  auto lines = help_lines(keys);
  int w = std::min(r.w - 4, 86), h = std::min(r.h - 2, static_cast<int>(lines.size()) + 3);
  Rect box{r.x + (r.w - w) / 2, r.y + (r.h - h) / 2, w, h};
  Style bg{palette::white, palette::panel_bg};
  c.fill(box, U' ', bg);
  c.box(box, {palette::sky_blue, palette::panel_bg}, "Keys - Esc or ? closes, j/k scroll");
  int rows = h - 2;
  int first = std::clamp(s.help_scroll, 0, std::max(0, static_cast<int>(lines.size()) - rows));
  for (int i = 0; i < rows && first + i < static_cast<int>(lines.size()); ++i) {
    const std::string& l = lines[static_cast<std::size_t>(first + i)];
    c.text(box.x + 2, box.y + 1 + i, l.substr(0, std::min<std::size_t>(l.size(), 14)),
           {palette::yellow, palette::panel_bg, true}, box.w - 4);
    if (l.size() > 14) c.text(box.x + 16, box.y + 1 + i, l.substr(14), bg, box.w - 18);
  }
}

void draw_quit_prompt(Canvas& c, Rect r, const AppState& s) {
  long unsaved = 0;
  int drives = 0;
  for (const auto& d : s.drives)
    if (d.unsaved_edits > 0) {
      unsaved += d.unsaved_edits;
      ++drives;
    }
  std::vector<std::string> lines;
  if (unsaved > 0) {
    lines.push_back(std::to_string(unsaved) + " unsaved edits in " + std::to_string(drives) +
                    (drives == 1 ? " drive." : " drives."));
    lines.push_back("They are safe in the journal either way.");
  }
  // Each running job and what quitting does to it, then the choices: cancel them and quit, or back.
  for (const auto& j : s.quit_jobs) {
    lines.push_back("Running: " + j.name);
    lines.push_back("  quitting " + j.effect);
  }
  const bool jobs = !s.quit_jobs.empty();
  lines.push_back("");
  if (unsaved > 0) {
    lines.push_back(jobs ? "y  save, cancel the jobs and quit" : "y  save and quit");
    lines.push_back(jobs ? "n  cancel the jobs, quit without saving" : "n  quit without saving");
  } else {
    lines.push_back(jobs ? "y  cancel the jobs and quit" : "y  quit");
  }
  lines.push_back(jobs ? "Esc  go back (the jobs go on)" : "Esc  go back");
  int w = std::min(r.w - 2, 72), h = std::min(r.h, static_cast<int>(lines.size()) + 2);
  Rect box{r.x + (r.w - w) / 2, r.y + (r.h - h) / 2, w, h};
  Style bg{palette::white, palette::panel_bg};
  c.fill(box, U' ', bg);
  c.box(box, {palette::orange, palette::panel_bg}, "Quit?");
  for (std::size_t i = 0; i < lines.size() && static_cast<int>(i) + 2 < h; ++i)
    c.text(box.x + 2, box.y + 1 + static_cast<int>(i), lines[i], bg, box.w - 4);
}

}  // namespace gd::ui
