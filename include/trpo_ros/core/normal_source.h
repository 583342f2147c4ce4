#pragma once
/// @file normal_source.h
/// Standard normal draws for the core's own randomness (network initialisation, the
/// derivative-free search distributions): Box-Muller on mt19937_64. Unlike
/// std::normal_distribution, the sequence is the same with every standard library, so
/// a seed means the same run everywhere.

#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Core>

namespace trpo_ros {

class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : engine_(seed) {}

  /// One N(0, 1) draw. Draws come in (cos, sin) pairs of one Box-Muller transform.
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // in (0, 1]: the log stays finite
    const double u2 = uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * M_PI * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

  /// Fills `out` with draws in storage (column-major) order. Allocates nothing.
  void fill(Eigen::Ref<Eigen::MatrixXd> out) {
    double* data = out.data();
    for (Eigen::Index i = 0; i < out.size(); ++i) data[i] = next();
  }

 private:
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  ///< [0, 1)

  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace trpo_ros
