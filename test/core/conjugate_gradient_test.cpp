#include "trpo_ros/core/conjugate_gradient.h"

#include <stdexcept>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "numerical_checks.h"

namespace trpo_ros {
namespace {

using testing::AllocationCounter;
using testing::randomMatrix;
using testing::randomVector;

LinearOperator matrixOperator(const Eigen::MatrixXd& a) {
  return [&a](const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd* out) {
    out->noalias() = a * v;
  };
}

Eigen::MatrixXd randomSpd(int n, std::uint64_t seed) {
  const Eigen::MatrixXd b = randomMatrix(n, n, seed);
  return b * b.transpose() + 0.5 * Eigen::MatrixXd::Identity(n, n);
}

TEST(ConjugateGradient, SolvesARandomSpdSystemToTolerance) {
  const Eigen::MatrixXd a = randomSpd(40, 1);
  const Eigen::VectorXd b = randomVector(40, 2);
  ConjugateGradientSettings settings;
  settings.max_iterations = 200;
  settings.residual_tolerance = 1e-20;
  ConjugateGradientResult result;
  conjugateGradient(matrixOperator(a), b, settings, &result);
  const Eigen::VectorXd exact = a.ldlt().solve(b);
  EXPECT_TRUE(result.positive_definite);
  EXPECT_LT(result.residual_norm * result.residual_norm, 1e-20);
  EXPECT_LT((a * result.x - b).norm(), 1e-8);
  EXPECT_LT((result.x - exact).norm() / exact.norm(), 1e-8);
  EXPECT_LE(result.iterations, 200);
  EXPECT_NEAR(result.x_dot_ax, result.x.dot(a * result.x), 1e-8 * result.x_dot_ax);
}

TEST(ConjugateGradient, StopsAtTheIterationCapAndReportsTheTrueResidual) {
  const Eigen::MatrixXd a = randomSpd(40, 3);
  const Eigen::VectorXd b = randomVector(40, 4);
  ConjugateGradientSettings settings;
  settings.max_iterations = 3;
  ConjugateGradientResult result;
  conjugateGradient(matrixOperator(a), b, settings, &result);
  EXPECT_EQ(result.iterations, 3);
  EXPECT_NEAR(result.residual_norm, (b - a * result.x).norm(), 1e-9 * b.norm());
  EXPECT_GT(result.residual_norm, 1e-3);  // 3 steps cannot solve a 40-dimensional system
  EXPECT_NEAR(result.x_dot_ax, result.x.dot(a * result.x), 1e-9 * result.x_dot_ax);
}

TEST(ConjugateGradient, ConvergesInAsManyStepsAsDistinctEigenvalues) {
  // Two distinct eigenvalues: exact in 2 steps, then the residual test stops it.
  Eigen::VectorXd d(6);
  d << 1, 1, 1, 4, 4, 4;
  const Eigen::MatrixXd a = d.asDiagonal();
  const Eigen::VectorXd b = randomVector(6, 5);
  ConjugateGradientSettings settings;
  settings.max_iterations = 10;
  settings.residual_tolerance = 1e-24;
  ConjugateGradientResult result;
  conjugateGradient(matrixOperator(a), b, settings, &result);
  EXPECT_EQ(result.iterations, 2);
  EXPECT_LT((result.x - b.cwiseQuotient(d)).norm(), 1e-12);
}

TEST(ConjugateGradient, ZeroRightHandSideAndIndefiniteMatrices) {
  const Eigen::MatrixXd a = randomSpd(5, 6);
  ConjugateGradientResult result;
  conjugateGradient(matrixOperator(a), Eigen::VectorXd::Zero(5), ConjugateGradientSettings{},
                    &result);
  EXPECT_EQ(result.iterations, 0);
  EXPECT_EQ(result.x, Eigen::VectorXd::Zero(5));
  EXPECT_EQ(result.x_dot_ax, 0.0);

  Eigen::MatrixXd indefinite = Eigen::MatrixXd::Zero(2, 2);
  indefinite(0, 0) = 1.0;
  indefinite(1, 1) = -1.0;
  Eigen::VectorXd b(2);
  b << 0.0, 1.0;
  conjugateGradient(matrixOperator(indefinite), b, ConjugateGradientSettings{}, &result);
  EXPECT_FALSE(result.positive_definite);
  EXPECT_EQ(result.x, Eigen::VectorXd::Zero(2));

  ConjugateGradientSettings bad;
  bad.max_iterations = -1;
  EXPECT_THROW(conjugateGradient(matrixOperator(a), b, bad, &result), std::invalid_argument);
}

TEST(ConjugateGradient, TheIterationLoopAllocatesNothing) {
  const Eigen::MatrixXd a = randomSpd(300, 7);
  const Eigen::VectorXd b = randomVector(300, 8);
  const LinearOperator op = matrixOperator(a);
  ConjugateGradientResult result;
  ConjugateGradientSettings settings;
  settings.residual_tolerance = 0.0;
  conjugateGradient(op, b, settings, &result);  // sizes result.x
  long allocations[2];
  const int iterations[2] = {1, 25};
  for (int i = 0; i < 2; ++i) {
    settings.max_iterations = iterations[i];
    AllocationCounter counter;
    conjugateGradient(op, b, settings, &result);
    allocations[i] = counter.count();
    EXPECT_EQ(result.iterations, iterations[i]);
  }
  EXPECT_EQ(allocations[0], allocations[1]);  // the per-call work vectors only
  EXPECT_LE(allocations[1], 3);               // r, p, A p
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
