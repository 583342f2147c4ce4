#include "trpo_ros/core/normalizer.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "numerical_checks.h"

namespace trpo_ros {
namespace {

using testing::randomMatrix;

TEST(ObservationNormalizer, IsTheClippedIdentityBeforeData) {
  const ObservationNormalizer normalizer(3, 2.0);
  Eigen::VectorXd raw(3), out;
  raw << 0.5, -1.5, 7.0;
  normalizer.normalize(raw, &out);
  EXPECT_NEAR(out(0), 0.5, 1e-7);
  EXPECT_NEAR(out(1), -1.5, 1e-7);
  EXPECT_EQ(out(2), 2.0);
}

TEST(ObservationNormalizer, BatchMergesEqualOnePassOverAllData) {
  // Rows with very different offsets and scales; the merge must not lose precision.
  Eigen::MatrixXd data = randomMatrix(3, 1000, 1);
  data.row(0) = data.row(0) * 1e-3 + Eigen::RowVectorXd::Constant(1000, 1e4);
  data.row(2) *= 50.0;
  ObservationNormalizer merged(3);
  merged.update(data.leftCols(1));
  merged.update(data.middleCols(1, 372));
  merged.update(data.rightCols(627));
  const Eigen::VectorXd mean = data.rowwise().mean();
  const Eigen::VectorXd std =
      ((data.colwise() - mean).rowwise().squaredNorm() / 1000.0).cwiseSqrt();
  EXPECT_EQ(merged.count(), 1000.0);
  EXPECT_LT((merged.mean() - mean).cwiseQuotient(mean.cwiseAbs() + std).cwiseAbs().maxCoeff(),
            1e-12);
  EXPECT_LT((merged.stddev() - std).cwiseQuotient(std).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ObservationNormalizer, NormalizesAndClips) {
  Eigen::MatrixXd data(2, 4);
  data << 1, 2, 3, 4,  //
      10, 10, 10, 10;  // constant: std 0 must map to 0, not NaN
  ObservationNormalizer normalizer(2, 1.0);
  normalizer.update(data);
  Eigen::VectorXd raw(2), out;
  raw << 3.0, 10.0;
  normalizer.normalize(raw, &out);
  EXPECT_NEAR(out(0), 0.5 / std::sqrt(1.25), 1e-7);
  EXPECT_EQ(out(1), 0.0);
  raw << 100.0, 11.0;
  normalizer.normalize(raw, &out);
  EXPECT_EQ(out(0), 1.0);
  EXPECT_EQ(out(1), 1.0);

  Eigen::MatrixXd batch_out;
  normalizer.normalizeBatch(data, &batch_out);
  for (int j = 0; j < 4; ++j) {
    normalizer.normalize(data.col(j), &out);
    EXPECT_EQ(batch_out.col(j), out);
  }
}

TEST(ObservationNormalizer, StateRoundTripsAndContinuesTheRunningStatistics) {
  const Eigen::MatrixXd data = randomMatrix(4, 300, 2, 3.0);
  ObservationNormalizer a(4, 3.0);
  a.update(data.leftCols(100));
  ObservationNormalizer b(4);
  b.setState(a.state());
  EXPECT_EQ(b.mean(), a.mean());
  EXPECT_EQ(b.stddev(), a.stddev());
  EXPECT_EQ(b.count(), a.count());
  EXPECT_EQ(b.clip(), 3.0);
  a.update(data.rightCols(200));
  b.update(data.rightCols(200));
  EXPECT_LT((a.mean() - b.mean()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((a.stddev() - b.stddev()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ObservationNormalizer, SetMomentsContinuesTheRunningStatisticsBitForBit) {
  const Eigen::MatrixXd data = randomMatrix(4, 300, 3, 3.0);
  ObservationNormalizer a(4, 2.5);
  a.update(data.leftCols(120));
  ObservationNormalizer b(4, 2.5);
  b.setMoments(a.count(), a.mean(), a.m2());
  // operator== on doubles: exact equality, no tolerance.
  EXPECT_EQ(b.count(), a.count());
  EXPECT_EQ(b.mean(), a.mean());
  EXPECT_EQ(b.m2(), a.m2());
  EXPECT_EQ(b.stddev(), a.stddev());
  ObservationNormalizer via_state(4, 2.5);  // the policy-file route: M2 rounded through std
  via_state.setState(a.state());

  a.update(data.rightCols(180));
  b.update(data.rightCols(180));
  via_state.update(data.rightCols(180));
  EXPECT_EQ(b.count(), a.count());
  EXPECT_EQ(b.mean(), a.mean());
  EXPECT_EQ(b.m2(), a.m2());
  EXPECT_EQ(b.stddev(), a.stddev());
  Eigen::MatrixXd out_a, out_b;
  a.normalizeBatch(data, &out_a);
  b.normalizeBatch(data, &out_b);
  EXPECT_EQ(out_b, out_a);
  // What setMoments is for: setState goes through the std, rounded, so after it the same
  // update may differ in the last bits (it does in the default build; FMA may round it
  // back), within rounding of the running statistics.
  EXPECT_LT((via_state.m2() - a.m2()).cwiseAbs().maxCoeff(), 1e-12 * a.m2().cwiseAbs().maxCoeff());

  // Count 0 is a normaliser without data: the clipped identity again.
  b.setMoments(0.0, Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(4));
  EXPECT_EQ(b.count(), 0.0);
  EXPECT_EQ(b.stddev(), Eigen::VectorXd::Ones(4));
  EXPECT_EQ(b.clip(), 2.5);
  Eigen::VectorXd raw(4), out;
  raw << 0.5, -1.0, 2.0, 9.0;
  b.normalize(raw, &out);
  EXPECT_NEAR(out(1), -1.0, 1e-7);
  EXPECT_EQ(out(3), 2.5);
}

void expectSetMomentsThrows(double count, const Eigen::VectorXd& mean, const Eigen::VectorXd& m2,
                            const std::string& fragment) {
  ObservationNormalizer normalizer(2);
  normalizer.update(randomMatrix(2, 10, 4));
  const ObservationNormalizer before = normalizer;
  try {
    normalizer.setMoments(count, mean, m2);
    ADD_FAILURE() << "accepted moments that should fail with '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
  EXPECT_EQ(normalizer.count(), before.count());
  EXPECT_EQ(normalizer.mean(), before.mean());
  EXPECT_EQ(normalizer.m2(), before.m2());
  EXPECT_EQ(normalizer.stddev(), before.stddev());
}

TEST(ObservationNormalizer, SetMomentsRejectsBadMomentsAndStaysUnchanged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(2), zeros = Eigen::VectorXd::Zero(2);
  expectSetMomentsThrows(5.0, Eigen::VectorXd::Ones(3), ones, "need 2 entries, got 3 and 2");
  expectSetMomentsThrows(5.0, ones, Eigen::VectorXd::Ones(1), "need 2 entries, got 2 and 1");
  expectSetMomentsThrows(-1.0, ones, ones, "count must be finite and >= 0");
  expectSetMomentsThrows(nan, ones, ones, "count must be finite and >= 0");
  expectSetMomentsThrows(5.0, Eigen::Vector2d(0.0, nan), ones, "must be finite");
  expectSetMomentsThrows(5.0, ones, Eigen::Vector2d(1.0, -0.5), "m2 non-negative");
  expectSetMomentsThrows(0.0, ones, zeros, "count 0 (no data) needs zero mean and m2");
  expectSetMomentsThrows(0.0, zeros, ones, "count 0 (no data) needs zero mean and m2");
}

TEST(ObservationNormalizer, RejectsBadInput) {
  EXPECT_THROW(ObservationNormalizer(0), std::invalid_argument);
  EXPECT_THROW(ObservationNormalizer(2, 0.0), std::invalid_argument);
  ObservationNormalizer normalizer(2);
  EXPECT_THROW(normalizer.update(Eigen::MatrixXd::Zero(3, 2)), std::invalid_argument);
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(2, 2);
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(normalizer.update(nan), std::invalid_argument);
  EXPECT_EQ(normalizer.count(), 0.0);
  Eigen::VectorXd out;
  EXPECT_THROW(normalizer.normalize(Eigen::VectorXd::Zero(3), &out), std::invalid_argument);
  NormalizerState state = normalizer.state();
  state.std(0) = -1.0;
  EXPECT_THROW(normalizer.setState(state), std::invalid_argument);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
