// Per-frame gaze work the app does on every cursor move: the real gaze map of one frame.
#include <benchmark/benchmark.h>

#include "core/gaze/gaze_map.hpp"

static void BM_real_gaze_map(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = w / 2;
  std::vector<gd::GazeSample> samples;
  for (int i = 0; i < 6000; ++i) samples.push_back({i / 60.0, 0.5f + 0.001f * (i % 50), 0.4f, true});
  double t = 30.0;
  for (auto _ : state) {
    auto pts = gd::gaze_points_in_window(samples, t, 0.5);
    cv::Mat m = gd::gaze_map_from_points(pts, w, h, 0.05);
    benchmark::DoNotOptimize(m.data);
    t += 0.05;
    if (t > 99) t = 30;
  }
}
BENCHMARK(BM_real_gaze_map)->Arg(64)->Arg(200)->Arg(320);

BENCHMARK_MAIN();
