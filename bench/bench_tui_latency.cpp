// Key-to-screen latency of the review TUI at 160x50, measured through its controller and text
// canvas (the same code the ncurses loop runs, minus the terminal's own output), while the
// background MC job runs, a :retrain child trains at low priority and, between keys, the UI thread
// fills the drive's KL/CC as the event loop does. Bursts of keys 20 ms apart, as a fast typist, with
// pauses; reported as percentiles (p50, p90, p99, max in ms). Target: p99 under 20 ms.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include "app/tui/controller.hpp"
#include "views/screen.hpp"
#include "views/text_canvas.hpp"

namespace fs = std::filesystem;
using namespace gd;

static double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

static void BM_key_to_screen(benchmark::State& state) {
  fs::path tmp = fs::temp_directory_path() / ("gazedrop-latency-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::copy(fs::path(GAZEDROP_SOURCE_DIR) / "sample_data", tmp, fs::copy_options::recursive);
  std::error_code ec;
  for (auto& e : fs::directory_iterator(tmp))
    if (e.is_directory()) fs::remove_all(e.path() / ".gazedrop", ec);
  std::vector<double> lat;
  bool retrain_seen = false, mc_seen = false, stats_seen = false;
  for (auto _ : state) {
    Problems p;
    auto session = app::ReviewSession::open({tmp}, p);
    ui::AppState st;
    app::Controller ctl(session, st, ui::Keymap::defaults());
    ctl.set_executable(GAZEDROP_BIN);
    ctl.load_model(session.model_path());
    for (char c : std::string(":retrain epochs=5\r")) ctl.on_key(c);
    const int keys[] = {'l', 'l', 'L', 'h', 'l', 'H', 'l', 'l'};
    ui::TextCanvas canvas(160, 50);
    double due = now_ms();
    for (int i = 0; i < static_cast<int>(state.range(0)); ++i) {
      // Between keys the event loop fills the drive's KL/CC in 8 ms slices; a key that arrives
      // during a slice waits for it, so the latency counts from when the key was due.
      // Bursts of 40 keys with a 300 ms pause between them: the fill runs in the pauses (it waits
      // for 150 ms without input), and the first key after a pause may find a slice running.
      due += i % 40 == 0 ? 300 : 20;
      while (now_ms() < due) {
        if (ctl.fill_gaze_stats(now_ms() / 1000.0, 0.008)) {
          stats_seen = true;
        } else {
          const double wait = std::min(due - now_ms(), 1000.0 * ctl.next_tick_in(now_ms() / 1000.0) + 0.5);
          std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(std::max(0.0, wait)));
        }
      }
      double t0 = due;
      ctl.on_key(keys[i % 8]);
      ctl.poll_jobs();
      canvas.clear();
      ui::draw_screen(canvas, st, ctl.keymap());
      lat.push_back(now_ms() - t0);
      retrain_seen = retrain_seen || (ctl.retrain_job() && !ctl.retrain_job()->finished());
      mc_seen = mc_seen || !st.jobs.empty();
    }
    for (char c : std::string(":cancel\r")) ctl.on_key(c);
  }
  std::sort(lat.begin(), lat.end());
  auto pct = [&](double q) {
    return lat[std::min(lat.size() - 1, static_cast<std::size_t>(q * static_cast<double>(lat.size())))];
  };
  state.counters["p50_ms"] = pct(0.50);
  state.counters["p90_ms"] = pct(0.90);
  state.counters["p99_ms"] = pct(0.99);
  state.counters["max_ms"] = lat.back();
  state.counters["keys"] = static_cast<double>(lat.size());
  state.counters["retrain_running"] = retrain_seen;
  state.counters["mc_job_running"] = mc_seen;
  state.counters["stats_filling"] = stats_seen;
  fs::remove_all(tmp);
}
BENCHMARK(BM_key_to_screen)->Arg(400)->Iterations(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
