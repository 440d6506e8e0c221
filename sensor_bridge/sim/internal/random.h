#ifndef LOCUS_SENSOR_BRIDGE_SIM_INTERNAL_RANDOM_H_
#define LOCUS_SENSOR_BRIDGE_SIM_INTERNAL_RANDOM_H_

#include <cstdint>
#include <random>

namespace locus::sim::internal {

// Random numbers reproducible across standard libraries: std::mt19937_64 is
// specified bit for bit, the <random> distributions are not, so the
// simulator draws through these instead.
class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1).
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal (Box-Muller; the second variate is cached).
  double Gaussian();

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// A seed for the independent stream `stream` of `seed` (SplitMix64 mixing).
uint64_t DeriveSeed(uint64_t seed, uint64_t stream);

}  // namespace locus::sim::internal

#endif  // LOCUS_SENSOR_BRIDGE_SIM_INTERNAL_RANDOM_H_
