// splitmix64 (splitmix64.h) against the reference generator's outputs for state 1234567
// (the test vector of Vigna's splitmix64.c as used by rand_xoshiro), and the pure mix
// as the generator's first output.
#include "trpo_ros/core/splitmix64.h"

#include <cstdint>

#include <gtest/gtest.h>

namespace trpo_ros {
namespace {

TEST(Splitmix64, MatchesTheReferenceSequence) {
  std::uint64_t state = 1234567;
  const std::uint64_t expected[] = {6457827717110365317ull, 3203168211198807973ull,
                                    9817491932198370423ull, 4593380528125082431ull,
                                    16408922859458223821ull};
  for (std::uint64_t value : expected) EXPECT_EQ(splitmix64(&state), value);
}

TEST(Splitmix64, MixIsTheGeneratorsNextOutput) {
  std::uint64_t state = 42;
  const std::uint64_t mixed = splitmix64(state);
  EXPECT_EQ(splitmix64(&state), mixed);
  EXPECT_EQ(state, 42 + 0x9E3779B97F4A7C15ull);
  static_assert(splitmix64(std::uint64_t{0}) == 0xE220A8397B1DCDAFull, "first output of state 0");
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
