#include "app/tui/controller.hpp"

#include <curses.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "app/tui/flags.hpp"
#include "core/gaze/gaze_map.hpp"
#include "core/util/clock.hpp"
#include "core/util/csv.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "views/timeline_view.hpp"

namespace gd::app {

using ui::Action;

Controller::Controller(ReviewSession& session, ui::AppState& state, ui::Keymap keymap)
    : session_(session),
      state_(state),
      keymap_(std::move(keymap)),
      predictions_(session, state),
      compare_(session, state, ModelSlot::b),
      retrain_(state, predictions_, compare_) {
  state_.drives.clear();
  for (std::size_t i = 0; i < session_.drives().size(); ++i) state_.drives.push_back(session_.drive_state(i));
  // The first drive that opened is on screen first (ReviewSession::open makes sure there is one).
  state_.active = 0;
  while (state_.active + 1 < static_cast<int>(state_.drives.size()) && !state_.drive()->open_error.empty())
    ++state_.active;
  state_.cursor = 0;
  positions_.assign(state_.drives.size(), 0);
  load_current_frame();
  const auto& d = *state_.drive();
  if (!d.open_error.empty())
    set_message(d.name + " cannot be opened: " + d.open_error, true);
  else if (!d.editable)
    set_message("read-only: " + d.read_only_reason, true);
}

// Jobs first, each within a bounded time (docs/review-tui.md, "Background jobs"): the retraining
// child is stopped and its partial model deleted, the export cancelled, the MC worker stopped.
Controller::~Controller() {
  // Every job is told first, so that they stop side by side; then each is waited for.
  if (export_) export_->cancel();
  predictions_.cancel();
  compare_.cancel();
  retrain_.stop();
  export_.reset();
  compare_.stop();
  predictions_.stop();
}

std::vector<std::string> Controller::running_jobs() const {
  std::vector<std::string> jobs;
  if (retrain_.running()) jobs.push_back("retraining " + retrain_.output_name());
  if (export_ && !export_->done()) jobs.push_back("an export");
  return jobs;
}

void Controller::apply_config(const TuiConfig& config) {
  state_.flag_rule = config.flag_rule;
  state_.export_dir = config.export_dir;
  predictions_.set_mc_passes(config.mc_passes);
  compare_.set_mc_passes(config.mc_passes);
  retrain_.set_launcher(config.retrain_mpi);
}

void Controller::jump_to_flagged(int direction, long n) {
  const ui::DriveState& d = *state_.drive();
  auto rules = parse_flag_rules(state_.flag_rule);
  if (!rules) {
    set_message("flag rule '" + state_.flag_rule + "' is not valid", true);
    return;
  }
  auto f = nth_flagged(d, state_.cursor, direction, n, *rules);
  if (!f) {
    set_message("no frame flagged by " + state_.flag_rule + " yet" +
                (predictions_.active() ? " (the MC job is still filling in)" : " (no model: no predictions)"));
    return;
  }
  // "flag 3/11", and a notice when the jump went round the end of the drive.
  const std::vector<long> hits = flagged_frames(d, *rules);
  const long index = std::lower_bound(hits.begin(), hits.end(), *f) - hits.begin() + 1;
  const long from = state_.cursor;
  const bool wrapped = direction > 0 ? *f <= from : *f >= from;
  move_to(*f);
  std::string m = "flag " + std::to_string(index) + "/" + std::to_string(hits.size()) + " by " + state_.flag_rule +
                  ": var " + fixed(flag_value(d, *f, FlagMetric::var), 4) + ", err " +
                  fixed(flag_value(d, *f, FlagMetric::err), 3) + ", KL " + fixed(flag_value(d, *f, FlagMetric::kl), 2);
  if (!state_.compare_model.empty()) m += ", A-B " + fixed(d.results[static_cast<std::size_t>(*f)].diff(), 3);
  if (wrapped) m += direction > 0 ? " (wrapped to the start)" : " (wrapped to the end)";
  set_message(m);
}

// `2]`: the second segment start after the cursor; as far as there are when fewer.
void Controller::jump_to_segment(int direction, long n) {
  const ui::DriveState& d = *state_.drive();
  const long cur = state_.cursor;
  std::vector<long> starts;
  for (const auto& sg : d.segments)
    if (direction > 0 ? sg.start > cur : sg.start < cur) starts.push_back(sg.start);
  std::sort(starts.begin(), starts.end());
  starts.erase(std::unique(starts.begin(), starts.end()), starts.end());
  if (direction < 0) std::reverse(starts.begin(), starts.end());
  if (starts.empty()) {
    set_message(direction > 0 ? "no segment after this frame" : "no segment before this frame");
    return;
  }
  const long k = std::min(n, static_cast<long>(starts.size()));
  move_to(starts[static_cast<std::size_t>(k - 1)]);
  if (k < n)
    set_message("only " + std::to_string(k) + (k == 1 ? " segment " : " segments ") +
                (direction > 0 ? "after" : "before") + " that frame: went to the " +
                (direction > 0 ? "last" : "first"));
}

std::pair<long, long> Controller::pending_range() const {
  return {std::min(*state_.pending_mark, state_.cursor), std::max(*state_.pending_mark, state_.cursor) + 1};
}

void Controller::commit_exclude() {
  if (!state_.pending_mark) {
    set_message("no pending start: press i at the first frame to exclude", true);
    return;
  }
  const auto [a0, b0] = pending_range();
  std::optional<Segment> under;  // the first overtake the range cuts, for the message
  for (const auto& sg : state_.drive()->segments)
    if (!under && sg.kind == SegmentKind::overtake && sg.start < b0 && a0 < sg.end) under = sg;
  if (apply_edit(LabelEdit::exclude(a0, b0), "exclude " + std::to_string(a0) + "-" + std::to_string(b0 - 1) + " added" +
                                                 (under ? ", cut out of " + to_string(*under) : "") + " (u undoes)"))
    state_.pending_mark.reset();
}

void Controller::split_segment() {
  const long cur = state_.cursor;
  const auto sg = segment_at(state_.drive()->segments, cur);
  if (!sg) {
    set_message("no segment under the cursor", true);
    return;
  }
  if (cur == sg->start) {
    set_message("the cursor is on the first frame of " + to_string(*sg) + ": move into it to split", true);
    return;
  }
  apply_edit(LabelEdit::split(*sg, cur), to_string(*sg) + " split: " + std::to_string(sg->start) + "-" +
                                             std::to_string(cur - 1) + " and " + std::to_string(cur) + "-" +
                                             std::to_string(sg->end - 1));
}

void Controller::show_worst(std::size_t n, const std::string& rank) {
  state_.list = {};
  state_.list.rank = rank;
  state_.list.size = n;
  refresh_worst();
  state_.mode = ui::Mode::list;
}

// Rebuilt while the MC jobs fill in; the selection stays on its frame while that is still listed.
void Controller::refresh_worst() {
  const ui::DriveState& d = *state_.drive();
  ui::FrameList& l = state_.list;
  const FlagMetric metric = metric_from_name(l.rank).value_or(FlagMetric::var);
  const std::optional<long> selected =
      l.frames.empty() ? std::nullopt : std::optional<long>(l.frames[static_cast<std::size_t>(l.selected)]);
  const bool compared = !state_.compare_model.empty();
  l.title = "the " + std::to_string(l.size) + " frames of " + d.name + " with the largest " +
            (metric == FlagMetric::var    ? "MC variance"
             : metric == FlagMetric::err  ? "error"
             : metric == FlagMetric::diff ? "|A - B|"
                                          : "KL");
  l.frames = worst_frames(d, l.size, metric);
  l.lines.clear();
  const std::size_t digits = std::to_string(std::max(0L, d.frames - 1)).size();
  for (long f : l.frames) {
    std::string number = std::to_string(f);
    number.insert(0, digits - std::min(digits, number.size()), ' ');  // the columns line up
    std::string line = "frame " + number + "  var " + fixed(flag_value(d, f, FlagMetric::var), 4) + "  err " +
                       fixed(flag_value(d, f, FlagMetric::err), 3);
    if (compared) {
      const float diff = d.results[static_cast<std::size_t>(f)].diff();
      line += "  A-B " + (std::isnan(diff) ? std::string("n/a") : (diff >= 0 ? "+" : "") + fixed(diff, 3));
    }
    if (in_segment(d.segments, f, SegmentKind::overtake)) line += "  overtake";
    l.lines.push_back(line);
  }
  l.selected = std::clamp(l.selected, 0, std::max(0, static_cast<int>(l.frames.size()) - 1));
  if (selected)
    if (auto it = std::find(l.frames.begin(), l.frames.end(), *selected); it != l.frames.end())
      l.selected = static_cast<int>(it - l.frames.begin());
}

DriveSession& Controller::session_drive() { return session_.drives()[static_cast<std::size_t>(state_.active)]; }

void Controller::sync_labels() {
  session_.sync_labels(static_cast<std::size_t>(state_.active), *state_.drive());
  predictions_.labels_changed();
  compare_.labels_changed();
}

// What a drive that could not be opened (no frames, no labels) still takes: drives, commands, help, quit.
bool Controller::frameless_action(Action a) {
  switch (a) {
    case Action::next_drive:
    case Action::prev_drive:
    case Action::command:
    case Action::help:
    case Action::quit:
    case Action::redraw:
      return true;
    default:
      return false;
  }
}

void Controller::set_message(std::string m, bool error) {
  state_.message = std::move(m);
  state_.message_is_error = error;
}

void Controller::load_current_frame() {
  ui::FrameContent& f = state_.frame;
  const DriveSession& s = session_.drives()[static_cast<std::size_t>(state_.active)];
  f = ui::FrameContent{};
  f.frame = state_.cursor;
  if (!s.open_error.empty()) f.image_error = "cannot be opened: " + s.open_error;
  if (s.drive.frame_count() == 0) return;
  ui::DriveState& view = *state_.drive();
  f.t = s.drive.frames()[static_cast<std::size_t>(state_.cursor)].t;
  // A frame that fails to decode is a bad frame from now on (the timeline marks it). One whose file
  // is known missing is not tried.
  const Problem* known_bad = s.drive.bad_frame(state_.cursor);
  if (known_bad && known_bad->file == s.drive.frame_path(state_.cursor).string()) {
    f.image_error = "no image";
  } else if (s.drive.has_images()) {
    try {
      f.image = s.drive.image(state_.cursor)->clone();
    } catch (const InputError& e) {
      f.image_error = e.problems().items().empty() ? "cannot decode this frame" : e.problems().items().front().str();
      view.bad_frames.emplace(state_.cursor, f.image_error);
    }
  }
  if (const std::string* bad = view.bad_reason(state_.cursor)) f.bad_reason = *bad;
  // Display resolution is enough for the heat map; the metrics use their own size.
  const int w = 160, h = std::max(1, s.drive.meta().height * 160 / std::max(1, s.drive.meta().width));
  f.trail = gaze_points_in_window(s.drive.gaze(), f.t, 0.5);
  try {
    f.real_gaze = real_gaze_map(s.drive, state_.cursor, w, h).map;
    if (s.estimated && s.estimated->available())
      if (auto m = s.estimated->map(state_.cursor)) f.estimated_gaze = *m;
    // KL and CC at the metrics' resolution, on every cursor move (well under a millisecond).
    compute_gaze_stats(state_.active, state_.cursor);
  } catch (const InputError& e) {
    set_message(e.problems().items().front().str(), true);
  }
}

void Controller::compute_gaze_stats(int drive, long frame) {
  const DriveSession& s = session_.drives()[static_cast<std::size_t>(drive)];
  ui::FrameResult& r = state_.drives[static_cast<std::size_t>(drive)].results[static_cast<std::size_t>(frame)];
  FrameGazeStats g = gaze_stats_.frame(s.drive, frame, s.estimated.get());
  if (g.vs_blob) {
    r.kl_blob = static_cast<float>(g.vs_blob->kl);
    r.cc_blob = static_cast<float>(g.vs_blob->cc);
  }
  if (g.vs_estimated) {
    r.kl_est = static_cast<float>(g.vs_estimated->kl);
    r.cc_est = static_cast<float>(g.vs_estimated->cc);
  }
}

bool Controller::fill_gaze_stats(double now, double budget_s) {
  if (now < last_input_ + kIdleBeforeFill) return false;  // the user is typing: keys first
  using clock = std::chrono::steady_clock;
  const auto deadline =
      clock::now() + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(budget_s));
  const int n = static_cast<int>(state_.drives.size());
  if (static_cast<int>(stats_next_.size()) != n) stats_next_.assign(static_cast<std::size_t>(n), 0);
  // The drive on screen only: a dataset of many long drives without a cache would otherwise keep
  // a core busy running the gaze network for drives nobody looks at.
  const int d = state_.active;
  if (d < 0 || d >= n) return false;
  bool changed = false;
  long& next = stats_next_[static_cast<std::size_t>(d)];
  const long frames = static_cast<long>(state_.drives[static_cast<std::size_t>(d)].results.size());
  for (; next < frames; ++next) {
    if (clock::now() >= deadline) return changed;
    try {
      compute_gaze_stats(d, next);
    } catch (const InputError&) {
      // The frame's problem is shown when the cursor gets there.
    }
    changed = true;
  }
  return changed;
}

bool Controller::gaze_stats_pending() const {
  const std::size_t d = static_cast<std::size_t>(state_.active);
  if (state_.active < 0 || d >= state_.drives.size()) return false;
  return d >= stats_next_.size() || stats_next_[d] < static_cast<long>(state_.drives[d].results.size());
}

void Controller::move_to(long frame) {
  const ui::DriveState* d = state_.drive();
  if (!d || d->frames == 0) return;
  long clamped = std::clamp(frame, 0L, d->frames - 1);
  if (clamped != state_.cursor) {
    state_.cursor = clamped;
    load_current_frame();
    predictions_.prioritise(clamped);
    compare_.prioritise(clamped);
    if (!state_.frame.bad_reason.empty())
      set_message("bad frame " + std::to_string(clamped) + ": " + state_.frame.bad_reason, true);
  }
}

bool Controller::apply_edit(const LabelEdit& e, const std::string& what) {
  DriveSession& s = session_drive();
  if (!s.labels.editable()) {
    set_message("read-only drive: " + (s.read_only_reason.empty() ? std::string("cannot edit") : s.read_only_reason),
                true);
    return false;
  }
  try {
    s.labels.apply(e);
  } catch (const std::invalid_argument& ex) {
    set_message(ex.what(), true);
    return false;
  } catch (const IoError& ex) {
    set_message(std::string("edit not made: ") + ex.what(), true);
    return false;
  }
  sync_labels();
  set_message(what);
  return true;
}

void Controller::save_all() {
  int saved = 0;
  for (std::size_t i = 0; i < session_.drives().size(); ++i) {
    DriveSession& s = session_.drives()[i];
    if (!s.labels.editable() || !s.labels.dirty()) continue;
    try {
      s.labels.save();
      ++saved;
    } catch (const IoError& e) {
      set_message(std::string("save failed: ") + e.what() + " (edits are safe in the journal)", true);
      return;
    }
    session_.sync_labels(i, state_.drives[i]);
  }
  set_message(saved == 0 ? "nothing to save" : "saved " + std::to_string(saved) + (saved == 1 ? " drive" : " drives"));
}

void Controller::switch_drive(int delta) {
  int n = static_cast<int>(state_.drives.size());
  if (n < 2) return;
  // Each drive keeps its cursor: Tab there and back returns to the frame it was on.
  positions_.resize(static_cast<std::size_t>(n), 0);
  positions_[static_cast<std::size_t>(state_.active)] = state_.cursor;
  state_.active = static_cast<int>(((state_.active + delta) % n + n) % n);
  state_.cursor =
      std::clamp(positions_[static_cast<std::size_t>(state_.active)], 0L, std::max(0L, state_.drive()->frames - 1));
  state_.pending_mark.reset();
  state_.playing = false;
  load_current_frame();
  predictions_.start_job();  // the old drive's job stops; what it computed is in its cache
  compare_.start_job();
  const auto& d = *state_.drive();
  if (!d.open_error.empty())
    set_message(d.name + " cannot be opened: " + d.open_error, true);
  else
    set_message(d.name + (d.editable ? "" : " (read-only: " + d.read_only_reason + ")"), !d.editable);
}

bool Controller::on_action(Action a, std::optional<long> count) {
  ui::DriveState* d = state_.drive();
  if (!d) return a != Action::quit;
  if (!d->open_error.empty() && !frameless_action(a)) {
    set_message(d->name + " cannot be opened (Tab goes to the next drive): " + d->open_error, true);
    return true;
  }
  const long n = d->frames;
  const long step = std::max(1L, count.value_or(1));
  const long second = std::max(1L, static_cast<long>(std::lround(d->fps)));
  const long cur = state_.cursor;
  auto seg_here = [&]() { return segment_at(d->segments, cur); };
  switch (a) {
    case Action::step_back:
      move_to(cur - step);
      break;
    case Action::step_forward:
      move_to(cur + step);
      break;
    case Action::back_10:
      move_to(cur - 10 * step);
      break;
    case Action::forward_10:
      move_to(cur + 10 * step);
      break;
    case Action::back_second:
      move_to(cur - second * step);
      break;
    case Action::forward_second:
      move_to(cur + second * step);
      break;
    case Action::first_frame:
    case Action::last_frame: {
      // With a count, `42G` (or `42g`) goes to frame 42.
      const long target = count ? *count : a == Action::first_frame ? 0 : n - 1;
      move_to(target);
      if (target >= n)
        set_message(
            "frame " + std::to_string(target) + " is outside 0.." + std::to_string(n - 1) + "; went to the nearest",
            true);
      break;
    }
    case Action::play_pause:
      state_.playing = !state_.playing;
      play_clock_ = -1;
      if (state_.playing && state_.cursor >= n - 1) move_to(0);
      break;
    case Action::speed_up:
      state_.play_speed = std::min(16.0, state_.play_speed * 2);
      set_message("speed x" + fixed(state_.play_speed, 2));
      break;
    case Action::slow_down:
      state_.play_speed = std::max(0.125, state_.play_speed / 2);
      set_message("speed x" + fixed(state_.play_speed, 2));
      break;
    case Action::prev_segment:
      jump_to_segment(-1, step);
      break;
    case Action::next_segment:
      jump_to_segment(+1, step);
      break;
    case Action::mark_start:
      state_.pending_mark = cur;
      set_message("pending start at frame " + std::to_string(cur) +
                  ": move, then o commits an overtake segment, X an exclude");
      break;
    case Action::commit_exclude:
      commit_exclude();
      break;
    case Action::split_segment:
      split_segment();
      break;
    case Action::commit_overtake: {
      if (!state_.pending_mark) {
        set_message("no pending start: press i at the first frame of the overtake", true);
        break;
      }
      const auto [a0, b0] = pending_range();
      if (apply_edit(LabelEdit::add({SegmentKind::overtake, a0, b0}),
                     "overtake " + std::to_string(a0) + "-" + std::to_string(b0 - 1) + " added"))
        state_.pending_mark.reset();
      break;
    }
    case Action::move_start:
    case Action::move_end: {
      // The segment under the cursor, or the nearest one on the side being moved towards.
      std::optional<Segment> target = seg_here();
      if (!target) {
        for (const auto& sg : d->segments) {
          if (a == Action::move_start && sg.start > cur && (!target || sg.start < target->start)) target = sg;
          if (a == Action::move_end && sg.end <= cur && (!target || sg.end > target->end)) target = sg;
        }
      }
      if (!target) {
        set_message("no segment to move", true);
        break;
      }
      if (a == Action::move_start)
        apply_edit(LabelEdit::set_start(*target, cur),
                   "start of " + to_string(*target) + " moved to " + std::to_string(cur));
      else
        apply_edit(LabelEdit::set_end(*target, cur + 1),
                   "end of " + to_string(*target) + " moved to " + std::to_string(cur));
      break;
    }
    case Action::delete_segment: {
      auto sg = seg_here();
      if (!sg) {
        set_message("no segment under the cursor", true);
        break;
      }
      apply_edit(LabelEdit::remove(*sg), to_string(*sg) + " deleted (u undoes)");
      break;
    }
    case Action::toggle_kind: {
      auto sg = seg_here();
      if (!sg) {
        set_message("no segment under the cursor", true);
        break;
      }
      SegmentKind k = sg->kind == SegmentKind::overtake ? SegmentKind::exclude : SegmentKind::overtake;
      apply_edit(LabelEdit::set_kind(*sg, k), to_string(*sg) + " is now " + to_string(k));
      break;
    }
    case Action::undo:
    case Action::redo: {
      DriveSession& s = session_drive();
      if (!s.labels.editable()) {
        set_message("read-only drive", true);
        break;
      }
      try {
        std::string what = a == Action::undo ? s.labels.undo() : s.labels.redo();
        sync_labels();
        set_message(what.empty() ? (a == Action::undo ? "nothing to undo" : "nothing to redo")
                                 : (a == Action::undo ? "undid: " : "redid: ") + what);
      } catch (const IoError& e) {
        set_message(std::string("not done: ") + e.what(), true);
      }
      break;
    }
    case Action::export_frame:
      start_export(false);
      break;
    case Action::export_segment:
      start_export(true);
      break;
    case Action::flag_next:
      jump_to_flagged(+1, step);
      break;
    case Action::flag_prev:
      jump_to_flagged(-1, step);
      break;
    case Action::next_drive:
    case Action::prev_drive: {
      const long drives = std::max(1L, static_cast<long>(state_.drives.size()));
      switch_drive(static_cast<int>((a == Action::next_drive ? 1 : -1) * (step % drives)));
      break;
    }
    case Action::zoom_in: {
      // No deeper than the window can narrow: the label then always says the real zoom, and Z
      // takes the same number of presses back out.
      const int deepest = ui::max_zoom(n);
      if (state_.zoom >= deepest)
        set_message("zoomed in as far as it goes: " + std::to_string(std::min(n, ui::kMinZoomSpan)) + " frames across");
      state_.zoom = static_cast<int>(std::min<long>(state_.zoom + step, deepest));
      break;
    }
    case Action::zoom_out:
      state_.zoom = static_cast<int>(std::max<long>(state_.zoom - step, 0));
      break;
    case Action::toggle_heat:
    case Action::toggle_outline:
    case Action::toggle_trail: {
      ui::Overlays& o = state_.overlays;
      bool& on = a == Action::toggle_heat ? o.heat : a == Action::toggle_outline ? o.outline : o.trail;
      on = !on;
      set_message(std::string(a == Action::toggle_heat      ? "real gaze heat map"
                              : a == Action::toggle_outline ? "estimated gaze outline"
                                                            : "gaze trail") +
                  (on ? " on" : " off"));
      break;
    }
    case Action::heat_fainter:
    case Action::heat_stronger: {
      ui::Overlays& o = state_.overlays;
      o.opacity = std::clamp(o.opacity + (a == Action::heat_stronger ? 0.25 : -0.25), 0.25, 1.0);
      o.heat = true;
      set_message("heat map opacity " + std::to_string(static_cast<int>(std::lround(o.opacity * 100))) + "%");
      break;
    }
    case Action::command:
      state_.mode = ui::Mode::command;
      state_.command_line.clear();
      history_pos_ = history_.size();
      break;
    case Action::help:
      state_.mode = ui::Mode::help;
      state_.help_scroll = 0;
      break;
    case Action::quit:
      // A running MC job alone does not ask (its results are cached as they come); it is listed
      // when the prompt shows for the other jobs or unsaved edits.
      state_.quit_jobs = quit_effects();
      if (state_.any_unsaved() || !running_jobs().empty())
        state_.mode = ui::Mode::confirm_quit;
      else
        quit_ = true;
      break;
    case Action::redraw:
      break;
  }
  return !quit_;
}

bool Controller::on_key(int key) {
  last_input_ = now_s();
  if (key == KEY_RESIZE) return true;
  switch (state_.mode) {
    case ui::Mode::command:
      return handle_command_key(key);
    case ui::Mode::help:
      return handle_help_key(key);
    case ui::Mode::confirm_quit:
      return handle_quit_key(key);
    case ui::Mode::list:
      return handle_list_key(key);
    case ui::Mode::normal:
      break;
  }
  if (key == 3) return on_action(Action::quit);  // Ctrl-C in raw mode
  if ((key >= '1' && key <= '9') || (key == '0' && !state_.count.empty())) {
    if (state_.count.size() < 7) state_.count += static_cast<char>(key);
    return true;
  }
  if (keymap_.lookup(ui::Mode::normal, key) == ui::ModalAction::close) {
    state_.count.clear();
    state_.pending_mark.reset();
    set_message("");
    return true;
  }
  std::optional<long> count;
  if (!state_.count.empty()) count = std::stol(state_.count);
  state_.count.clear();
  auto a = keymap_.lookup(key);
  if (!a) {
    set_message("key " + ui::key_name(key) + " does nothing here (? lists the keys)");
    return true;
  }
  set_message("");  // a message is news about the last key: the next one clears it
  return on_action(*a, count);
}

void Controller::on_mouse(const MouseEvent& e, int w, int h) {
  last_input_ = now_s();
  if (state_.mode != ui::Mode::normal) return;
  if (e.kind == MouseEvent::Kind::wheel_up) {
    on_action(Action::step_back);
    return;
  }
  if (e.kind == MouseEvent::Kind::wheel_down) {
    on_action(Action::step_forward);
    return;
  }
  ui::ScreenLayout l = ui::layout_screen(w, h, state_);
  if (l.too_small || !l.timeline.contains(e.x, e.y)) return;
  if (auto f = ui::timeline_frame_at(l.timeline, state_, e.x)) move_to(*f);
}

bool Controller::on_tick(double now) {
  if (!state_.playing) return false;
  const ui::DriveState* d = state_.drive();
  if (!d || d->frames == 0) return false;
  double interval = 1.0 / std::max(0.1, d->fps * state_.play_speed);
  if (play_clock_ < 0) {
    play_clock_ = now;
    return false;
  }
  long steps = static_cast<long>((now - play_clock_) / interval);
  if (steps <= 0) return false;
  play_clock_ += steps * interval;
  long before = state_.cursor;
  move_to(state_.cursor + steps);
  if (state_.cursor >= d->frames - 1) {
    state_.playing = false;
    set_message("end of drive");
  }
  return state_.cursor != before;
}

double Controller::next_tick_in(double now) const {
  const double fill_in = gaze_stats_pending() ? std::max(0.0, last_input_ + kIdleBeforeFill - now) : 1.0;
  if (!state_.playing) return fill_in;
  const ui::DriveState* d = state_.drive();
  double interval = 1.0 / std::max(0.1, d->fps * state_.play_speed);
  if (play_clock_ < 0) return 0;
  return std::min(fill_in, std::max(0.0, play_clock_ + interval - now));
}

}  // namespace gd::app
