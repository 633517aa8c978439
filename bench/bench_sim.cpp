// The simulator's per-frame costs when making drives: physics + expert for one frame period, the
// driver-view render, and the PNG encoding the drive writer does (RLE strategy, as `gazedrop sim`
// uses it, next to zlib's default strategy at levels 6 and 9 for comparison).
// The end-to-end figure is `time gazedrop sim --out DIR --seconds 60 --seed 1` (5 tracks x 1200 frames).
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>

#include "core/sim/expert.hpp"
#include "core/sim/scenario.hpp"

using namespace gd::sim;

namespace {
const char* track_of(const benchmark::State& state) {
  static const char* names[] = {"T1", "T2", "T3", "T4", "T5"};
  return names[state.range(0)];
}
ScenarioConfig config(const char* track) {
  ScenarioConfig c;
  c.track = track;
  c.seed = 4;
  c.fps = 20;
  c.road_length = 60000;
  return c;
}
}  // namespace

static void BM_sim_step(benchmark::State& state) {
  Scenario sc(config(track_of(state)));
  ExpertDriver expert(ExpertOptions{});
  expert.reset(sc);
  for (auto _ : state) {
    const ExpertDecision d = expert.decide(sc);
    sc.set_cruise_speed(d.cruise_speed);
    benchmark::DoNotOptimize(sc.step(d.steering_deg).s);
  }
  state.SetLabel(track_of(state));
}
BENCHMARK(BM_sim_step)->DenseRange(0, 4);

static void BM_sim_render(benchmark::State& state) {
  Scenario sc(config(track_of(state)));
  ExpertDriver expert(ExpertOptions{});
  expert.reset(sc);
  cv::Mat view;
  for (auto _ : state) {
    state.PauseTiming();
    sc.step(expert.decide(sc).steering_deg);
    state.ResumeTiming();
    sc.render(view);
    benchmark::DoNotOptimize(view.data);
  }
  state.SetLabel(track_of(state));
}
BENCHMARK(BM_sim_render)->DenseRange(0, 4);

static void BM_png_encode(benchmark::State& state) {
  Scenario sc(config("T5"));
  for (int i = 0; i < 40; ++i) sc.step(0.3);
  cv::Mat view;
  sc.render(view);
  std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, static_cast<int>(state.range(0))};
  if (state.range(1)) params.insert(params.end(), {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE});
  std::vector<uchar> buf;
  for (auto _ : state) {
    cv::imencode(".png", view, buf, params);
    benchmark::DoNotOptimize(buf.data());
  }
  state.counters["bytes"] = static_cast<double>(buf.size());
}
BENCHMARK(BM_png_encode)->Args({9, 1})->Args({6, 0})->Args({9, 0});

BENCHMARK_MAIN();
