// The simulation layer's generator: xoshiro256** reference output, seeding by
// (seed, stream), exact state round trip, and the moments of its draws.

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "trpo_ros/sim/random.h"

namespace trpo_ros {
namespace {

// xoshiro256** from the state {1, 2, 3, 4}: the first outputs of the reference
// implementation (Blackman and Vigna, xoshiro256starstar.c).
TEST(Rng, MatchesTheReferenceAlgorithm) {
  Rng rng;
  rng.setState({1, 2, 3, 4});
  const std::uint64_t expected[] = {11520ULL, 0ULL, 1509978240ULL, 1215971899390074240ULL};
  for (const std::uint64_t value : expected) EXPECT_EQ(rng.next(), value);
}

TEST(Rng, SeedAndStreamSelectIndependentStates) {
  EXPECT_EQ(Rng(1, 0).state(), Rng(1, 0).state());
  EXPECT_NE(Rng(1, 0).state(), Rng(1, 1).state());
  EXPECT_NE(Rng(1, 0).state(), Rng(2, 0).state());
  // Swapping seed and stream does not give the same generator.
  EXPECT_NE(Rng(1, 2).state(), Rng(2, 1).state());
  Rng reseeded(9, 9);
  reseeded.seed(1, 1);
  EXPECT_EQ(reseeded.state(), Rng(1, 1).state());
}

TEST(Rng, StateRoundTripContinuesTheStream) {
  Rng a(42, 3);
  for (int i = 0; i < 10; ++i) a.next();
  Rng b;
  b.setState(a.state());
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.next(), b.next());
  EXPECT_THROW(b.setState({0, 0, 0, 0}), std::invalid_argument);
}

TEST(Rng, UniformAndNormalMoments) {
  Rng rng(7);
  const int n = 200000;
  double sum = 0.0, square = 0.0, low = 1.0, high = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    sum += u;
    square += u * u;
    low = std::min(low, u);
    high = std::max(high, u);
  }
  EXPECT_GE(low, 0.0);
  EXPECT_LT(high, 1.0);
  EXPECT_NEAR(sum / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(square / n - (sum / n) * (sum / n), 1.0 / 12, 2e-3);

  Eigen::VectorXd normal(5);  // odd size: the last entry of each fill uses a fresh pair
  double mean = 0.0, second = 0.0, fourth = 0.0;
  const int fills = 40000;
  for (int i = 0; i < fills; ++i) {
    rng.fillNormal(normal);
    mean += normal.sum();
    second += normal.squaredNorm();
    fourth += normal.array().pow(4).sum();
  }
  const double count = 5.0 * fills;
  EXPECT_NEAR(mean / count, 0.0, 4 / std::sqrt(count));
  EXPECT_NEAR(second / count, 1.0, 0.02);
  EXPECT_NEAR(fourth / count, 3.0, 0.1);

  Eigen::VectorXd range(1000);
  rng.fillUniform(-0.5, 2.0, range);
  EXPECT_GE(range.minCoeff(), -0.5);
  EXPECT_LT(range.maxCoeff(), 2.0);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
