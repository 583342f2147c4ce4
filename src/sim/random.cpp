#include "trpo_ros/sim/random.h"

#include <cmath>
#include <stdexcept>

#include "trpo_ros/core/splitmix64.h"

namespace trpo_ros {

namespace {
inline std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

Rng::Rng(std::uint64_t seed, std::uint64_t stream) { this->seed(seed, stream); }

void Rng::seed(std::uint64_t seed, std::uint64_t stream) {
  // Mix the stream into the seed through splitmix64 itself, so (seed, stream) pairs that
  // differ anywhere give unrelated states.
  std::uint64_t x = seed;
  std::uint64_t mixed = splitmix64(&x);
  x = mixed ^ stream;
  splitmix64(&x);
  for (std::uint64_t& word : state_) word = splitmix64(&x);
  // splitmix64 outputs of consecutive counters are never all zero together.
}

std::uint64_t Rng::next() {
  const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
  const std::uint64_t t = state_[1] << 17;
  state_[2] ^= state_[0];
  state_[3] ^= state_[1];
  state_[1] ^= state_[2];
  state_[0] ^= state_[3];
  state_[2] ^= t;
  state_[3] = rotl(state_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

void Rng::fillUniform(double low, double high, Eigen::Ref<Eigen::VectorXd> out) {
  for (Eigen::Index i = 0; i < out.size(); ++i) out[i] = uniform(low, high);
}

void Rng::fillNormal(Eigen::Ref<Eigen::VectorXd> out) {
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  for (Eigen::Index i = 0; i < out.size(); i += 2) {
    // 1 - u lies in (0, 1], so the logarithm is finite.
    const double radius = std::sqrt(-2.0 * std::log(1.0 - uniform()));
    const double angle = kTwoPi * uniform();
    out[i] = radius * std::cos(angle);
    if (i + 1 < out.size()) out[i + 1] = radius * std::sin(angle);
  }
}

void Rng::setState(const State& state) {
  if (state[0] == 0 && state[1] == 0 && state[2] == 0 && state[3] == 0) {
    throw std::invalid_argument("Rng::setState: the all-zero state is invalid for xoshiro256**");
  }
  state_ = state;
}

}  // namespace trpo_ros
