// Random access in a long video drive: a jump to a random frame (seek to the key frame before it,
// decode forward, check the frame's time) against stepping to the next frame, in an H.264 video of
// GAZEDROP_BENCH_VIDEO_SECONDS (default 3600) at 30 fps, 640x360, made once with ffmpeg (a camera-like
// GOP of 2 s, B-frames) and kept in GAZEDROP_BENCH_VIDEO_DIR (default /tmp/gazedrop-bench-video).
// The index is built once (its time is printed) and then read from its cache, as a drive's is:
//   build/bench_video --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "core/drive/video_frames.hpp"
#include "core/drive/video_index.hpp"

namespace fs = std::filesystem;

namespace {

long seconds() {
  const char* s = std::getenv("GAZEDROP_BENCH_VIDEO_SECONDS");
  return s ? std::max(10L, std::atol(s)) : 3600;
}

fs::path dir() {
  const char* d = std::getenv("GAZEDROP_BENCH_VIDEO_DIR");
  return d ? fs::path(d) : fs::temp_directory_path() / "gazedrop-bench-video";
}

// The video and its index, made on first use.
gd::VideoFrames& video() {
  static std::unique_ptr<gd::VideoFrames> v;
  if (v) return *v;
  fs::create_directories(dir());
  const fs::path path = dir() / ("drive-" + std::to_string(seconds()) + "s.mp4");
  if (!fs::exists(path)) {
    const std::string cmd = "ffmpeg -v error -y -f lavfi -i testsrc2=size=640x360:rate=30 -t " +
                            std::to_string(seconds()) +
                            " -c:v libx264 -preset veryfast -g 60 -bf 2 -pix_fmt yuv420p '" + path.string() +
                            ".tmp.mp4'" + " && mv '" + path.string() + ".tmp.mp4' '" + path.string() + "'";
    std::fprintf(stderr, "bench_video: making %s (%ld s at 30 fps) with ffmpeg\n", path.c_str(), seconds());
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "bench_video: ffmpeg failed (is the ffmpeg package installed?)\n");
      std::exit(1);
    }
  }
  const fs::path cache = dir() / ("cache-" + std::to_string(seconds()));
  const bool cached = fs::exists(gd::video_index_cache_path(cache));
  const auto t0 = std::chrono::steady_clock::now();
  gd::VideoIndex ix = gd::load_or_build_video_index(path, cache);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "bench_video: index of %ld frames (%zu key frames) %s in %.2f s\n", ix.frame_count(),
               ix.keys.size(), cached ? "read from its cache" : "built", s);
  v = std::make_unique<gd::VideoFrames>(path, std::move(ix));
  return *v;
}

// A jump to a random frame anywhere in the video, each from wherever the last one left the decoder.
void BM_video_jump(benchmark::State& state) {
  gd::VideoFrames& v = video();
  std::mt19937 rng(1);
  std::uniform_int_distribution<long> pick(0, v.index().frame_count() - 1);
  const auto before = v.stats();
  for (auto _ : state) benchmark::DoNotOptimize(v.frame(pick(rng)).data);
  const auto after = v.stats();
  state.counters["decoded_per_jump"] =
      static_cast<double>(after.decoded - before.decoded) / static_cast<double>(state.iterations());
  state.counters["reopens"] = static_cast<double>(after.reopens - before.reopens);
}
BENCHMARK(BM_video_jump)->Unit(benchmark::kMillisecond)->Iterations(200);

// Stepping forward one frame, as the review TUI's l and the MC worker do.
void BM_video_step(benchmark::State& state) {
  gd::VideoFrames& v = video();
  long f = v.index().frame_count() / 3;
  v.frame(f);
  for (auto _ : state) benchmark::DoNotOptimize(v.frame(++f).data);
}
BENCHMARK(BM_video_step)->Unit(benchmark::kMillisecond)->Iterations(1000);

// Reading the cached index (what opening a drive costs when it was indexed before).
void BM_video_index_from_cache(benchmark::State& state) {
  video();
  const fs::path path = dir() / ("drive-" + std::to_string(seconds()) + "s.mp4");
  for (auto _ : state)
    benchmark::DoNotOptimize(gd::load_or_build_video_index(path, dir() / ("cache-" + std::to_string(seconds()))));
}
BENCHMARK(BM_video_index_from_cache)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
