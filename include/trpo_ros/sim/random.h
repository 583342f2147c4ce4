#pragma once
/// @file random.h
/// The simulation layer's random numbers: xoshiro256** (Blackman and Vigna 2018), whose
/// whole state is four 64-bit words, so it travels in a SimSnapshot and restores exactly.
/// Seeding expands (seed, stream) with splitmix64, so streams of different workers or
/// purposes never share a state for the same seed.

#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace trpo_ros {

/// xoshiro256** generator with uniform and standard normal draws. Not thread-safe; one
/// per thread. Copying it copies the stream (used for common random numbers).
class Rng {
 public:
  static constexpr int kStateWords = 4;
  using State = std::array<std::uint64_t, kStateWords>;

  /// State from splitmix64 applied to seed and stream (e.g. a worker id).
  explicit Rng(std::uint64_t seed = 0, std::uint64_t stream = 0);

  /// Re-seeds as the constructor does.
  void seed(std::uint64_t seed, std::uint64_t stream = 0);

  /// Next 64 random bits.
  std::uint64_t next();
  /// Uniform in [0, 1), 53 random bits.
  double uniform();
  /// Uniform in [low, high).
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  /// Fills `out` with independent U(low, high) draws.
  void fillUniform(double low, double high, Eigen::Ref<Eigen::VectorXd> out);
  /// Fills `out` with independent N(0, 1) draws (Box-Muller on pairs of uniforms; an odd
  /// last entry uses a fresh pair). Allocates nothing.
  void fillNormal(Eigen::Ref<Eigen::VectorXd> out);

  const State& state() const { return state_; }
  /// @throws std::invalid_argument for the all-zero state, which xoshiro never leaves.
  void setState(const State& state);

 private:
  State state_;
};

}  // namespace trpo_ros
