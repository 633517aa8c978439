// Deterministic random numbers for the simulator: xoshiro256** seeded through splitmix64, with our
// own uniform/normal/Poisson draws so that a seed gives the same stream with any standard library.
// Independent streams come from hashing (seed, stream id, ...) rather than from sharing one engine,
// so that adding draws in one part of the simulator never shifts the numbers of another.
#pragma once
#include <cstdint>
#include <initializer_list>

namespace gd::sim {

// splitmix64 finaliser: a good 64-bit mix, used for seeding and for hashing keys.
std::uint64_t mix64(std::uint64_t x);
// A key built from several integers (e.g. track seed, chunk index, side), order-sensitive.
std::uint64_t hash_key(std::initializer_list<std::uint64_t> parts);

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0);
  std::uint64_t next();
  double uniform();                      // [0, 1)
  double uniform(double lo, double hi);  // [lo, hi)
  int uniform_int(int lo, int hi);       // [lo, hi] inclusive
  bool chance(double p) { return uniform() < p; }
  double normal();  // N(0, 1), Box-Muller
  double normal(double mean, double sd) { return mean + sd * normal(); }
  double exponential(double mean);
  double lognormal_median(double median, double sigma_log);
  int poisson(double mean);  // Knuth's method (means below ~30)

 private:
  std::uint64_t s_[4];
  double spare_ = 0;
  bool has_spare_ = false;
};

// An Ornstein-Uhlenbeck process: zero-mean noise with standard deviation `sd` and correlation
// time `tau`, advanced exactly for any step (used for the expert's human-like wander).
class OuProcess {
 public:
  OuProcess(double sd, double tau) : sd_(sd), tau_(tau) {}
  double step(Rng& rng, double dt);
  double value() const { return x_; }
  void reset(double x = 0) { x_ = x; }

 private:
  double sd_, tau_, x_ = 0;
};

}  // namespace gd::sim
