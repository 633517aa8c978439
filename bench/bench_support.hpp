// What the engine's benchmarks share (bench_nn, bench_gaze_net): random inputs, the CPU other
// processes took meanwhile, and the counters compare_torch.sh reads (img/s, GFLOP/s, peak, foreign).
#pragma once
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace gd::bench {

constexpr double peak_gflops_per_core = 216;  // measured 512-bit FMA peak (docs/nn-speed.md)

inline std::vector<float> uniform(std::size_t n, std::uint64_t seed, float lo, float hi) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

// CPU that other processes used (or the hypervisor stole) while a benchmark ran, in cores: the machine
// is shared, and a figure measured while others ran is not a speed (the torch anchor's harness drops
// such blocks; compare_torch.sh keeps only repetitions with foreign < 0.15 cores).
class Interference {
 public:
  Interference() : wall_(std::chrono::steady_clock::now()), busy_(machine_busy()), own_(own_cpu()) {}
  double foreign_cores() const {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_).count();
    return wall > 0 ? ((machine_busy() - busy_) - (own_cpu() - own_)) / wall : 0;
  }

 private:
  static double machine_busy() {  // user nice system irq softirq steal, in seconds
    std::ifstream f("/proc/stat");
    std::string cpu;
    double v[8] = {};
    f >> cpu;
    for (double& x : v) f >> x;
    return (v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) / static_cast<double>(sysconf(_SC_CLK_TCK));
  }
  static double own_cpu() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  std::chrono::steady_clock::time_point wall_;
  double busy_, own_;
};

inline void counters(benchmark::State& state, double items, double flop, const Interference& interference) {
  state.counters["foreign"] = interference.foreign_cores();
  state.counters["img/s"] =
      benchmark::Counter(items * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["GFLOP/s"] =
      benchmark::Counter(flop * static_cast<double>(state.iterations()) / 1e9, benchmark::Counter::kIsRate);
  // Fraction of the peak of the threads used (the first benchmark argument is the thread count).
  state.counters["peak"] = benchmark::Counter(flop * static_cast<double>(state.iterations()) / 1e9 /
                                                  (peak_gflops_per_core * static_cast<double>(state.range(0))),
                                              benchmark::Counter::kIsRate);
}

}  // namespace gd::bench
