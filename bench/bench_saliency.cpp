// Per-frame gaze statistics, the work the TUI's stats panel does on every cursor move: KL and CC of the
// real map against the estimated map and against the centre blob (core/gaze/frame_gaze_stats.hpp), at the
// eval resolution (128x64) and at the frame resolution (320x160). Reported in microseconds per frame.
//   build/bench_saliency --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "core/gaze/frame_gaze_stats.hpp"
#include "core/gaze/saliency_metrics.hpp"

namespace {

// 100 s of 60 Hz samples wandering around the far point, a few invalid.
std::vector<gd::GazeSample> samples() {
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.f, 0.02f);
  std::vector<gd::GazeSample> s;
  for (int i = 0; i < 6000; ++i)
    s.push_back({i / 60.0, 0.5f + 0.1f * std::sin(i / 200.f) + n(rng), 0.42f + n(rng), i % 37 != 5});
  return s;
}

cv::Mat estimate(int w, int h) { return gd::gaze_map_from_points({{0.52f, 0.44f, 0.0}}, w, h, 0.08); }

// Args: comparison W, H, estimated map W, H. The maps exist already (the stats only).
void BM_frame_gaze_stats_maps(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const auto s = samples();
  cv::Mat real = gd::gaze_map_from_points(gd::gaze_points_in_window(s, 30.0, 0.5), w, h, 0.05);
  cv::Mat est = estimate(static_cast<int>(state.range(2)), static_cast<int>(state.range(3)));
  gd::FrameGazeStatsCalculator calc;
  for (auto _ : state) {
    gd::FrameGazeStats st = calc.compare(real, &est);
    benchmark::DoNotOptimize(st.vs_blob->kl);
    benchmark::DoNotOptimize(st.vs_estimated->cc);
  }
}
BENCHMARK(BM_frame_gaze_stats_maps)
    ->Args({128, 64, 128, 64})
    ->Args({320, 160, 320, 160})
    ->Args({320, 160, 128, 64})
    ->Unit(benchmark::kMicrosecond);

// The whole cursor move: the real map from the window's samples, then the stats (a new frame each time).
void BM_frame_gaze_stats_from_samples(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const auto s = samples();
  cv::Mat est = estimate(static_cast<int>(state.range(2)), static_cast<int>(state.range(3)));
  gd::FrameGazeStatsCalculator calc;
  double t = 30.0;
  for (auto _ : state) {
    cv::Mat real = gd::gaze_map_from_points(gd::gaze_points_in_window(s, t, 0.5), w, h, 0.05);
    gd::FrameGazeStats st = calc.compare(real, &est);
    benchmark::DoNotOptimize(st.vs_blob->kl);
    t = t > 99 ? 30.0 : t + 0.05;
  }
}
BENCHMARK(BM_frame_gaze_stats_from_samples)
    ->Args({128, 64, 128, 64})
    ->Args({320, 160, 320, 160})
    ->Args({320, 160, 128, 64})
    ->Unit(benchmark::kMicrosecond);

// KL alone at 128x64: kl_divergence (log_positive_normal) against the same loop with glibc's std::log,
// to show in one run what the vectorisable log buys.
void BM_kl_divergence(benchmark::State& state) {
  const auto s = samples();
  gd::SaliencyMap q(gd::gaze_map_from_points(gd::gaze_points_in_window(s, 30.0, 0.5), 128, 64, 0.05), "real map");
  gd::SaliencyMap p(estimate(128, 64), "estimated map");
  for (auto _ : state) benchmark::DoNotOptimize(gd::kl_divergence(q, p).value);
}
BENCHMARK(BM_kl_divergence)->Unit(benchmark::kMicrosecond);

void BM_kl_divergence_std_log(benchmark::State& state) {
  const auto s = samples();
  gd::SaliencyMap q(gd::gaze_map_from_points(gd::gaze_points_in_window(s, 30.0, 0.5), 128, 64, 0.05), "real map");
  gd::SaliencyMap p(estimate(128, 64), "estimated map");
  for (auto _ : state) {
    double kl = 0;
    for (long i = 0; i < q.pixels(); ++i)
      if (q.data()[i] > 0)
        kl += q.data()[i] * std::log(gd::saliency_eps + q.data()[i] / (p.data()[i] + gd::saliency_eps));
    benchmark::DoNotOptimize(kl);
  }
}
BENCHMARK(BM_kl_divergence_std_log)->Unit(benchmark::kMicrosecond);

// All five metrics from plain maps, as `gaze compare` computes them (fresh buffers, 30 fixations).
void BM_saliency_scores_all(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const auto s = samples();
  auto pts = gd::gaze_points_in_window(s, 30.0, 0.5);
  cv::Mat real = gd::gaze_map_from_points(pts, w, h, 0.05);
  cv::Mat est = estimate(w, h);
  gd::FixationMap f = gd::fixation_map(pts, w, h);
  for (auto _ : state) {
    gd::SaliencyScores sc = gd::saliency_scores(real, est, &f);
    benchmark::DoNotOptimize(sc.auc_judd.value);
  }
}
BENCHMARK(BM_saliency_scores_all)->Args({128, 64})->Args({320, 160})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
