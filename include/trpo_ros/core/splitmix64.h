#pragma once
/// @file splitmix64.h
/// splitmix64 (Steele, Lea and Flood 2014; Vigna's reference code): the one seed mixer
/// of trpo_ros. Seeds of the trainer's streams, the value function's minibatch order
/// and the simulation's generators (random.h) all come from it.

#include <cstdint>

namespace trpo_ros {

/// The generator's output for state `x`: x + 0x9E3779B97F4A7C15 through the
/// finaliser. A bijection of 64-bit words in which every input bit reaches every
/// output bit: nearby seeds give unrelated values.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// One step of the generator: returns splitmix64(*state) and advances *state.
constexpr std::uint64_t splitmix64(std::uint64_t* state) {
  const std::uint64_t output = splitmix64(*state);
  *state += 0x9E3779B97F4A7C15ull;
  return output;
}

}  // namespace trpo_ros
