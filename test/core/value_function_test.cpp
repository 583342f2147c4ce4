#include "trpo_ros/core/value_function.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "numerical_checks.h"

namespace trpo_ros {
namespace {

Eigen::MatrixXd gaussianMatrix(int rows, int cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

/// A smooth nonlinear function of 3-D inputs with a large offset and scale, as returns are.
Eigen::VectorXd syntheticTargets(const Eigen::MatrixXd& x) {
  Eigen::VectorXd y(x.cols());
  for (Eigen::Index n = 0; n < x.cols(); ++n) {
    y(n) = 200.0 + 60.0 * std::sin(x(0, n)) + 40.0 * x(1, n) * x(2, n) - 25.0 * x(2, n);
  }
  return y;
}

double variance(const Eigen::VectorXd& y) { return (y.array() - y.mean()).square().mean(); }

bool bitEqual(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

TEST(ValueFunction, LossGradientMatchesFiniteDifferences) {
  ValueFunctionSettings settings;
  settings.hidden_sizes = {5, 4};
  settings.epochs = 1;
  ValueFunction vf(3, settings, 11);
  const Eigen::MatrixXd x = gaussianMatrix(3, 17, 1);
  const Eigen::VectorXd y = syntheticTargets(x);
  vf.fit(x, y);  // non-trivial target statistics and weights
  ASSERT_NE(vf.targetMean(), 0.0);

  const Eigen::VectorXd theta = vf.theta();
  Eigen::VectorXd gradient;
  vf.loss(theta, x, y, &gradient);
  ASSERT_EQ(gradient.size(), vf.numParameters());
  const Eigen::VectorXd numeric = testing::finiteDifferenceGradient(
      [&](const Eigen::VectorXd& t) { return vf.loss(t, x, y); }, theta);
  EXPECT_LT(testing::relativeError(gradient, numeric), 1e-7);
}

TEST(ValueFunction, AdamStepsAllocateNothing) {
  for (const bool single_precision : {true, false}) {
    ValueFunctionSettings one_epoch, five_epochs;
    one_epoch.epochs = 1;
    five_epochs.epochs = 5;
    one_epoch.single_precision = five_epochs.single_precision = single_precision;
    ValueFunction a(3, one_epoch, 1), b(3, five_epochs, 1);
    const Eigen::MatrixXd x = gaussianMatrix(3, 640, 3);
    const Eigen::VectorXd y = syntheticTargets(x);
    a.fit(x, y);  // sizes the buffers
    b.fit(x, y);
    long allocations[2];
    {
      testing::AllocationCounter counter;
      a.fit(x, y);
      allocations[0] = counter.count();
    }
    {
      testing::AllocationCounter counter;
      b.fit(x, y);
      allocations[1] = counter.count();
    }
    // 10 vs 50 Adam steps: the same allocations, those of the loss evaluations around them.
    EXPECT_EQ(allocations[0], allocations[1]) << "single_precision " << single_precision;
  }
}

// The float fit (the default) against the double one on the same problem: hopper's
// sizes (11 inputs, 64-64, 10 epochs of 128, 2048 samples) and returns of the size
// hopper's (hundreds), over several fits as across training iterations.
TEST(ValueFunction, FloatFitFitsAsWellAsTheDoubleFit) {
  ValueFunctionSettings settings;
  settings.epochs = 10;
  settings.minibatch_size = 128;
  ValueFunctionSettings exact = settings;
  exact.single_precision = false;
  ValueFunction single(11, settings, 4), reference(11, exact, 4);
  ASSERT_TRUE(bitEqual(single.theta(), reference.theta()));
  for (int k = 0; k < 6; ++k) {
    const Eigen::MatrixXd x = gaussianMatrix(11, 2048, 30 + k);
    const Eigen::VectorXd y = syntheticTargets(x) + 10.0 * x.row(5).transpose();
    const ValueFitStats a = single.fit(x, y);
    const ValueFitStats b = reference.fit(x, y);
    EXPECT_EQ(a.steps, b.steps);
    if (k == 0) {
      EXPECT_LT(a.loss_after, 0.1 * a.loss_before);
    }
    // Measured: equal to 1e-7 relative (Adam's steps hardly feel the gradients' rounding).
    EXPECT_NEAR(a.loss_after, b.loss_after, 1e-4 * b.loss_after) << "fit " << k;
  }
  const Eigen::MatrixXd test_x = gaussianMatrix(11, 1000, 99);
  const Eigen::VectorXd test_y = syntheticTargets(test_x) + 10.0 * test_x.row(5).transpose();
  Eigen::VectorXd pa, pb;
  single.predict(test_x, &pa);
  reference.predict(test_x, &pb);
  const double mse_a = (pa - test_y).squaredNorm() / 1000.0;
  const double mse_b = (pb - test_y).squaredNorm() / 1000.0;
  EXPECT_LT(mse_a, 0.5 * variance(test_y));
  EXPECT_NEAR(mse_a, mse_b, 1e-4 * mse_b);
  // The same function, not only the same loss: the predictions' RMS difference is far
  // below the fit's own RMS error (measured: 5e-6 against 31).
  EXPECT_LT((pa - pb).norm() / std::sqrt(1000.0), 1e-4 * std::sqrt(mse_b));
  // The float path ran: its rounding shows in the last bits.
  EXPECT_FALSE(bitEqual(single.theta(), reference.theta()));
}

// predict() runs the network over chunks of columns: the same values as one pass over
// the whole batch, and allocations that do not grow with the batch.
TEST(ValueFunction, PredictInChunksMatchesOnePassAndAllocatesIndependentlyOfN) {
  ValueFunction vf(11, ValueFunctionSettings(), 6);
  const Eigen::MatrixXd x = gaussianMatrix(11, 2085, 8);  // 16 chunks of 128 and 37
  vf.fit(x, syntheticTargets(x));                     // non-trivial target statistics
  Eigen::VectorXd values;
  vf.predict(x, &values);
  Eigen::MatrixXd outputs;
  vf.network().forward(vf.theta(), x, &outputs);
  const Eigen::VectorXd one_pass =
      (outputs.row(0).transpose().array() * vf.targetStd() + vf.targetMean()).matrix();
  EXPECT_LT((values - one_pass).cwiseAbs().maxCoeff(), 1e-9 * one_pass.cwiseAbs().maxCoeff());
  long allocations[2];
  std::size_t largest[2];
  int k = 0;
  for (const int n : {1280, 12800}) {
    const Eigen::MatrixXd xn = gaussianMatrix(11, n, 9);
    Eigen::VectorXd vn(n);  // sized: only predict's own allocations count
    testing::AllocationCounter counter;
    vf.predict(xn, &vn);
    allocations[k] = counter.count();
    largest[k++] = counter.largest();
  }
  EXPECT_EQ(allocations[0], allocations[1]);
  EXPECT_EQ(largest[0], largest[1]);
  // One pass over the smaller batch would hold a 64 x 1280 activation, 640 KiB.
  EXPECT_LT(largest[1], sizeof(double) * 64 * 1280 / 4);
}

TEST(ValueFunction, FitOnASyntheticFunctionReducesTheLossSubstantially) {
  ValueFunction vf(3, ValueFunctionSettings(), 5);
  const Eigen::MatrixXd x = gaussianMatrix(3, 5000, 2);
  const Eigen::VectorXd y = syntheticTargets(x);
  // Several fits on fresh data, as across training iterations.
  ValueFitStats first = vf.fit(x, y);
  EXPECT_EQ(first.steps, 5 * (5000 / 64));
  EXPECT_GT(first.loss_before, 0.9 * (variance(y) + y.mean() * y.mean()));
  EXPECT_LT(first.loss_after, 0.1 * first.loss_before);
  for (int k = 0; k < 4; ++k) {
    const Eigen::MatrixXd xk = gaussianMatrix(3, 5000, 10 + k);
    vf.fit(xk, syntheticTargets(xk));
  }
  const Eigen::MatrixXd test_x = gaussianMatrix(3, 1000, 99);
  const Eigen::VectorXd test_y = syntheticTargets(test_x);
  Eigen::VectorXd prediction;
  vf.predict(test_x, &prediction);
  const double test_mse = (prediction - test_y).squaredNorm() / 1000.0;
  // Explains more than 90% of the variance on held-out inputs (measured: 97%).
  EXPECT_LT(test_mse, 0.1 * variance(test_y)) << "test MSE " << test_mse << " of " << variance(test_y);
}

TEST(ValueFunction, NewTargetStatisticsDoNotChangePredictions) {
  ValueFunctionSettings settings;
  settings.learning_rate = 1e-30;  // the fit then only rescales the output layer
  ValueFunction vf(3, settings, 3);
  const Eigen::MatrixXd x = gaussianMatrix(3, 50, 4);
  Eigen::VectorXd before, after;
  vf.predict(x, &before);
  const Eigen::VectorXd far_targets = Eigen::VectorXd::LinSpaced(50, 1e4, 3e4);
  vf.fit(x, far_targets);
  EXPECT_NEAR(vf.targetMean(), 2e4, 1e-6);
  vf.predict(x, &after);
  EXPECT_LT((after - before).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ValueFunction, HugeAndConstantTargetsDoNotBlowUp) {
  ValueFunction vf(3, ValueFunctionSettings(), 8);
  const Eigen::MatrixXd x = gaussianMatrix(3, 500, 6);
  Eigen::VectorXd y = 1e6 * syntheticTargets(x);
  y(7) = 1e12;  // an outlier
  const ValueFitStats stats = vf.fit(x, y);
  EXPECT_TRUE(vf.theta().allFinite());
  EXPECT_LT(stats.loss_after, stats.loss_before);
  const ValueFitStats constant = vf.fit(x, Eigen::VectorXd::Constant(500, -3.0));
  EXPECT_TRUE(vf.theta().allFinite());
  EXPECT_TRUE(std::isfinite(constant.loss_after));
  Eigen::VectorXd prediction;
  vf.predict(x, &prediction);
  EXPECT_TRUE(prediction.allFinite());
}

TEST(ValueFunction, RestoredStateFitsBitIdentically) {
  for (const bool single_precision : {true, false}) {
    ValueFunctionSettings settings;
    settings.single_precision = single_precision;
    ValueFunction a(3, settings, 21);
    const Eigen::MatrixXd x = gaussianMatrix(3, 300, 7);
    const Eigen::VectorXd y = syntheticTargets(x);
    a.fit(x, y);
    ValueFunction b(3, settings, 0);
    b.setState(a.state());
    a.fit(x, y);
    b.fit(x, y);
    EXPECT_TRUE(bitEqual(a.theta(), b.theta()));
    EXPECT_TRUE(bitEqual(a.state().adam_v, b.state().adam_v));
    EXPECT_EQ(a.state().adam_steps, b.state().adam_steps);
    // A different fit index gives a different shuffle, hence different weights.
    ValueFunction c(3, settings, 21);
    c.fit(x, y);
    EXPECT_FALSE(bitEqual(a.theta(), c.theta()));
  }
}

TEST(ValueFunction, RejectsBadInput) {
  ValueFunction vf(3, ValueFunctionSettings(), 1);
  const Eigen::MatrixXd x = gaussianMatrix(3, 10, 1);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(10);
  Eigen::VectorXd out;
  EXPECT_THROW(vf.fit(x, Eigen::VectorXd::Zero(9)), std::invalid_argument);
  EXPECT_THROW(vf.fit(gaussianMatrix(2, 10, 1), y), std::invalid_argument);
  EXPECT_THROW(vf.fit(Eigen::MatrixXd(3, 0), Eigen::VectorXd(0)), std::invalid_argument);
  y(4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(vf.fit(x, y), std::invalid_argument);
  EXPECT_THROW(vf.predict(gaussianMatrix(4, 2, 1), &out), std::invalid_argument);
  ValueFunctionState bad = vf.state();
  bad.target_std = 0.0;
  EXPECT_THROW(vf.setState(bad), std::invalid_argument);
  bad = vf.state();
  bad.adam_m.resize(3);
  EXPECT_THROW(vf.setState(bad), std::invalid_argument);
  ValueFunctionSettings settings;
  settings.minibatch_size = 0;
  EXPECT_THROW(ValueFunction(3, settings, 1), std::invalid_argument);
}

// value_function/threads: each minibatch in fixed blocks on as many threads. The fit is
// the one-thread fit to rounding, the same bits on every run (never the timing), and
// depends on the blocks only: 3 threads make the 2 blocks of a 128-sample minibatch, as
// 2 do. threads 1 is the one-pass fit bit for bit (the default's results unchanged).
TEST(ValueFunction, ThreadsGiveTheOneThreadFitToRoundingAndTheSameBitsEveryRun) {
  for (bool single : {true, false}) {
    ValueFunctionSettings settings;
    settings.epochs = 10;
    settings.minibatch_size = 128;
    settings.single_precision = single;
    const Eigen::MatrixXd x = gaussianMatrix(11, 2085, 40);
    const Eigen::VectorXd y = syntheticTargets(x) + 10.0 * x.row(5).transpose();
    const auto fitTwice = [&](int threads, ValueFitStats* last) {
      ValueFunctionSettings s = settings;
      s.threads = threads;
      ValueFunction vf(11, s, 4);
      vf.fit(x, y);
      *last = vf.fit(x, 0.5 * y);  // a second fit reuses the blocks' buffers
      return vf.theta();
    };
    ValueFitStats one_stats, two_stats, again_stats, three_stats;
    const Eigen::VectorXd one = fitTwice(1, &one_stats);
    const Eigen::VectorXd two = fitTwice(2, &two_stats);
    const Eigen::VectorXd three = fitTwice(3, &three_stats);
    for (int repeat = 0; repeat < 3; ++repeat) {
      ASSERT_TRUE(bitEqual(fitTwice(2, &again_stats), two)) << "run " << repeat;
    }
    EXPECT_TRUE(bitEqual(three, two));
    EXPECT_FALSE(bitEqual(two, one)) << "the blocks' sum is not the one-pass sum";
    EXPECT_EQ(two_stats.steps, one_stats.steps);
    EXPECT_NEAR(two_stats.loss_after, one_stats.loss_after, 1e-4 * one_stats.loss_after);
    EXPECT_LT((two - one).norm(), 1e-3 * one.norm());
    // The default settings' fit, one pass: threads 1 is it.
    ValueFunction reference(11, settings, 4);
    reference.fit(x, y);
    reference.fit(x, 0.5 * y);
    EXPECT_TRUE(bitEqual(reference.theta(), one));
  }
  ValueFunctionSettings bad;
  bad.threads = 0;
  EXPECT_EQ(valueFunctionSettingsProblem(bad), "threads must be in [1, 64], got 0");
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
