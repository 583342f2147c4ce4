#include "trpo_ros/core/estimators.h"

#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace trpo_ros {
namespace {

/// Two segments: steps 0-2 (3 steps) and 3-4 (2 steps), 1-D observations.
PathBatch twoSegments(bool first_terminal, bool second_terminal) {
  PathBatch b;
  b.rewards.resize(5);
  b.rewards << 1.0, 2.0, 3.0, 4.0, 5.0;
  b.observations = Eigen::MatrixXd::Zero(1, 5);
  b.actions = Eigen::MatrixXd::Zero(1, 5);
  b.segment_ends = {3, 5};
  b.segment_terminal = {first_terminal, second_terminal};
  b.final_observations = Eigen::MatrixXd::Zero(1, 2);
  return b;
}

TEST(Estimators, DiscountedReturnsByHand) {
  const PathBatch b = twoSegments(true, false);
  Eigen::VectorXd final_values(2);
  final_values << 100.0, 10.0;  // 100 must be ignored: segment 0 terminated
  Eigen::VectorXd r;
  discountedReturns(b, 0.5, final_values, &r);
  ASSERT_EQ(r.size(), 5);
  EXPECT_DOUBLE_EQ(r(2), 3.0);
  EXPECT_DOUBLE_EQ(r(1), 2.0 + 0.5 * 3.0);
  EXPECT_DOUBLE_EQ(r(0), 1.0 + 0.5 * 2.0 + 0.25 * 3.0);
  EXPECT_DOUBLE_EQ(r(4), 5.0 + 0.5 * 10.0);
  EXPECT_DOUBLE_EQ(r(3), 4.0 + 0.5 * 5.0 + 0.25 * 10.0);
}

TEST(Estimators, TerminationAndTruncationDifferByTheBootstrapOnly) {
  Eigen::VectorXd final_values(2);
  final_values << 7.0, -3.0;
  const double gamma = 0.9;
  Eigen::VectorXd terminal, truncated;
  discountedReturns(twoSegments(true, true), gamma, final_values, &terminal);
  discountedReturns(twoSegments(false, false), gamma, final_values, &truncated);
  // Truncated returns carry gamma^(steps to the segment end) * V(final).
  const double expected_diff[5] = {gamma * gamma * gamma * 7.0, gamma * gamma * 7.0,
                                   gamma * 7.0, gamma * gamma * -3.0, gamma * -3.0};
  for (int t = 0; t < 5; ++t) {
    EXPECT_NEAR(truncated(t) - terminal(t), expected_diff[t], 1e-12) << "t=" << t;
  }
}

TEST(Estimators, GaeByHand) {
  const PathBatch b = twoSegments(false, true);
  Eigen::VectorXd v(5), final_values(2);
  v << 0.5, 1.0, 1.5, 2.0, 2.5;
  final_values << 4.0, 99.0;  // 99 ignored: segment 1 terminated
  const double g = 0.9, l = 0.5;
  Eigen::VectorXd a, targets;
  generalizedAdvantages(b, g, l, v, final_values, &a, &targets);
  const double d2 = 3.0 + g * 4.0 - 1.5;
  const double d1 = 2.0 + g * 1.5 - 1.0;
  const double d0 = 1.0 + g * 1.0 - 0.5;
  const double d4 = 5.0 + 0.0 - 2.5;
  const double d3 = 4.0 + g * 2.5 - 2.0;
  EXPECT_DOUBLE_EQ(a(2), d2);
  EXPECT_DOUBLE_EQ(a(1), d1 + g * l * d2);
  EXPECT_DOUBLE_EQ(a(0), d0 + g * l * (d1 + g * l * d2));
  EXPECT_DOUBLE_EQ(a(4), d4);
  EXPECT_DOUBLE_EQ(a(3), d3 + g * l * d4);
  for (int t = 0; t < 5; ++t) EXPECT_DOUBLE_EQ(targets(t), a(t) + v(t));
}

/// A random batch of several segments with random terminal flags.
PathBatch randomBatch(std::mt19937_64* rng, Eigen::VectorXd* values,
                      Eigen::VectorXd* final_values) {
  std::normal_distribution<double> normal;
  PathBatch b;
  const int n = 40;
  b.rewards.resize(n);
  for (int t = 0; t < n; ++t) b.rewards(t) = normal(*rng);
  b.observations = Eigen::MatrixXd::Zero(2, n);
  b.actions = Eigen::MatrixXd::Zero(1, n);
  b.segment_ends = {7, 8, 20, 33, 40};
  b.segment_terminal = {true, false, false, true, false};
  b.final_observations = Eigen::MatrixXd::Zero(2, 5);
  values->resize(n);
  for (int t = 0; t < n; ++t) (*values)(t) = normal(*rng);
  final_values->resize(5);
  for (int s = 0; s < 5; ++s) (*final_values)(s) = normal(*rng);
  return b;
}

TEST(Estimators, GaeLambdaOneIsReturnsMinusValues) {
  std::mt19937_64 rng(3);
  Eigen::VectorXd v, fv, a, r;
  const PathBatch b = randomBatch(&rng, &v, &fv);
  generalizedAdvantages(b, 0.97, 1.0, v, fv, &a);
  discountedReturns(b, 0.97, fv, &r);
  EXPECT_LT((a - (r - v)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Estimators, GaeLambdaZeroIsTdError) {
  std::mt19937_64 rng(4);
  Eigen::VectorXd v, fv, a;
  const PathBatch b = randomBatch(&rng, &v, &fv);
  const double g = 0.95;
  generalizedAdvantages(b, g, 0.0, v, fv, &a);
  int begin = 0;
  for (std::size_t s = 0; s < b.segment_ends.size(); ++s) {
    const int end = b.segment_ends[s];
    for (int t = begin; t < end; ++t) {
      const double next =
          t + 1 < end ? v(t + 1) : (b.segment_terminal[s] ? 0.0 : fv(static_cast<int>(s)));
      // To rounding: a build with FMA contracts either side differently.
      const double td = b.rewards(t) + g * next - v(t);
      EXPECT_NEAR(a(t), td, 1e-14 * (std::abs(b.rewards(t)) + std::abs(next) + std::abs(v(t))))
          << "t=" << t;
    }
    begin = end;
  }
}

TEST(Estimators, StandardizeGivesMeanZeroStdOne) {
  Eigen::VectorXd x(4);
  x << 1.0, 2.0, 3.0, 10.0;
  standardize(&x);
  EXPECT_NEAR(x.mean(), 0.0, 1e-12);
  EXPECT_NEAR(std::sqrt(x.squaredNorm() / 4.0), 1.0, 1e-7);
  Eigen::VectorXd constant = Eigen::VectorXd::Constant(3, 5.0);
  standardize(&constant);
  EXPECT_EQ(constant, Eigen::VectorXd::Zero(3));
  Eigen::VectorXd empty;
  EXPECT_THROW(standardize(&empty), std::invalid_argument);
}

void expectThrowWith(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one mentioning '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Estimators, RejectsInconsistentInput) {
  Eigen::VectorXd fv = Eigen::VectorXd::Zero(2), v = Eigen::VectorXd::Zero(5), out;
  PathBatch b = twoSegments(true, true);
  expectThrowWith([&] { discountedReturns(b, 1.5, fv, &out); }, "gamma");
  expectThrowWith([&] { generalizedAdvantages(b, 0.9, -0.1, v, fv, &out); }, "lambda");
  expectThrowWith([&] { discountedReturns(b, 0.9, Eigen::VectorXd::Zero(3), &out); },
                  "final_values");
  expectThrowWith(
      [&] { generalizedAdvantages(b, 0.9, 0.9, Eigen::VectorXd::Zero(4), fv, &out); },
      "values");
  b.segment_ends = {3, 4};
  expectThrowWith([&] { discountedReturns(b, 0.9, fv, &out); }, "last segment");
  b.segment_ends = {3, 3};
  expectThrowWith([&] { discountedReturns(b, 0.9, fv, &out); }, "strictly increasing");
  b = twoSegments(true, true);
  b.segment_terminal.pop_back();
  expectThrowWith([&] { discountedReturns(b, 0.9, fv, &out); }, "segment_terminal");
  b = twoSegments(true, true);
  b.final_observations.resize(1, 1);
  expectThrowWith([&] { discountedReturns(b, 0.9, fv, &out); }, "final_observations");
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
