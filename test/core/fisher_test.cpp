#include "trpo_ros/core/fisher.h"

#include <random>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "numerical_checks.h"
#include "trpo_ros/core/conjugate_gradient.h"

namespace trpo_ros {
namespace {

using testing::AllocationCounter;
using testing::randomMatrix;
using testing::randomVector;
using testing::relativeError;

PolicyArchitecture architecture(const std::string& distribution, std::vector<int> hidden) {
  PolicyArchitecture a;
  a.distribution = distribution;
  a.observation_size = 3;
  a.action_size = distribution == "gaussian" ? 2 : 3;
  a.hidden_sizes = std::move(hidden);
  a.initial_log_std = -0.3;
  return a;
}

/// A batch whose old distributions are the policy's at theta, K actions per state.
TrpoBatch batchAt(const StochasticPolicy& policy, const Eigen::VectorXd& theta, int states, int k,
                  std::uint64_t seed) {
  TrpoBatch batch;
  batch.surrogate = k == 1 ? SurrogateKind::kSinglePath : SurrogateKind::kVineSelfNormalized;
  batch.actions_per_state = k;
  batch.observations = randomMatrix(policy.observationSize(), states, seed, 1.5);
  policy.distributions(theta, batch.observations, &batch.old_distributions);
  batch.actions.resize(policy.actionSize(), states * k);
  std::mt19937_64 engine(seed + 1);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Eigen::VectorXd noise(policy.noiseSize());
  for (int j = 0; j < states * k; ++j) {
    for (int i = 0; i < noise.size(); ++i) {
      noise(i) = policy.isDiscrete() ? uniform(engine) : normal(engine);
    }
    policy.distribution().sample(batch.old_distributions.col(j / k), noise, batch.actions.col(j));
  }
  batch.advantages = randomVector(states * k, seed + 2);
  return batch;
}

/// J_n (D x P) of the distribution parameters at state n, one column per unit tangent.
std::vector<Eigen::MatrixXd> explicitJacobians(const StochasticPolicy& policy,
                                               const Eigen::VectorXd& theta,
                                               const Eigen::MatrixXd& observations) {
  PolicyWorkspace ws;
  Eigen::MatrixXd params, jv;
  policy.distributions(theta, observations, &ws, &params);
  std::vector<Eigen::MatrixXd> jacobians(
      observations.cols(), Eigen::MatrixXd(policy.distributionSize(), policy.numParameters()));
  for (int i = 0; i < policy.numParameters(); ++i) {
    policy.distributionJvp(theta, Eigen::VectorXd::Unit(policy.numParameters(), i), &ws, &jv);
    for (Eigen::Index n = 0; n < observations.cols(); ++n) jacobians[n].col(i) = jv.col(n);
  }
  return jacobians;
}

Eigen::MatrixXd applyAll(FisherVectorProduct* fvp, int size) {
  Eigen::MatrixXd a(size, size);
  Eigen::VectorXd out;
  for (int i = 0; i < size; ++i) {
    fvp->apply(Eigen::VectorXd::Unit(size, i), &out);
    a.col(i) = out;
  }
  return a;
}

class FisherTest : public ::testing::TestWithParam<std::string> {};

TEST_P(FisherTest, EqualsExplicitJTransposeMJ) {
  const StochasticPolicy policy(architecture(GetParam(), {4}), 1);
  const Eigen::VectorXd theta = policy.theta() + randomVector(policy.numParameters(), 2, 0.5);
  const TrpoBatch batch = batchAt(policy, theta, 6, 1, 3);
  FisherSettings settings;
  settings.subsample = 1.0;
  settings.damping = 0.0;
  FisherVectorProduct fvp(policy, theta, batch, settings);
  const int p = policy.numParameters();
  const std::vector<Eigen::MatrixXd> j = explicitJacobians(policy, theta, batch.observations);
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(p, p);
  for (int n = 0; n < 6; ++n) {
    expected += j[n].transpose() *
                policy.distribution().fisherMatrix(batch.old_distributions.col(n)) * j[n];
  }
  expected /= 6.0;
  EXPECT_LT(relativeError(applyAll(&fvp, p), expected), 1e-12);
}

TEST_P(FisherTest, EqualsTheHessianOfMeanKlAtThetaOld) {
  const StochasticPolicy policy(architecture(GetParam(), {4}), 4);
  const Eigen::VectorXd theta = policy.theta() + randomVector(policy.numParameters(), 5, 0.5);
  const TrpoBatch batch = batchAt(policy, theta, 8, 1, 6);
  FisherSettings settings;
  settings.subsample = 1.0;
  settings.damping = 0.0;
  FisherVectorProduct fvp(policy, theta, batch, settings);
  // Gradient of mean_n KL(old_n || pi_theta'(s_n)) in theta', by backprop.
  const auto kl_gradient = [&](const Eigen::VectorXd& t) {
    PolicyWorkspace ws;
    Eigen::MatrixXd params, dkl;
    Eigen::VectorXd g;
    policy.distributions(t, batch.observations, &ws, &params);
    policy.distribution().klGradient(batch.old_distributions, params, &dkl);
    policy.distributionVjp(t, dkl / 8.0, &ws, &g);
    return g;
  };
  const int p = policy.numParameters();
  Eigen::MatrixXd hessian(p, p);
  const double h = 1e-5;
  for (int i = 0; i < p; ++i) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(p, i);
    hessian.col(i) = (kl_gradient(theta + h * e) - kl_gradient(theta - h * e)) / (2 * h);
  }
  EXPECT_LT(relativeError(applyAll(&fvp, p), hessian), 1e-7);
}

TEST_P(FisherTest, EmpiricalIsTheMeanOuterProductOfPerSampleScores) {
  const StochasticPolicy policy(architecture(GetParam(), {4}), 7);
  const Eigen::VectorXd theta = policy.theta() + randomVector(policy.numParameters(), 8, 0.5);
  const int k = 3;
  const TrpoBatch batch = batchAt(policy, theta, 5, k, 9);
  FisherSettings settings;
  settings.kind = FisherKind::kEmpirical;
  settings.subsample = 1.0;
  settings.damping = 0.0;
  FisherVectorProduct fvp(policy, theta, batch, settings);
  // g_j = d log pi(a_j | s_{j/K}) / d theta, one backward pass per sample.
  const int p = policy.numParameters();
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(p, p);
  for (int j = 0; j < 5 * k; ++j) {
    PolicyWorkspace ws;
    Eigen::MatrixXd params, score;
    Eigen::VectorXd g;
    policy.distributions(theta, batch.observations.col(j / k), &ws, &params);
    policy.distribution().logProbGradient(params, batch.actions.col(j), &score);
    policy.distributionVjp(theta, score, &ws, &g);
    expected += g * g.transpose();
  }
  expected /= 5.0 * k;
  EXPECT_LT(relativeError(applyAll(&fvp, p), expected), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(BothDistributions, FisherTest,
                         ::testing::Values("gaussian", "categorical"));

TEST_P(FisherTest, SinglePrecisionAgreesWithDoubleAtAnyScaleOfV) {
  PolicyArchitecture a = architecture(GetParam(), {64, 64});
  const StochasticPolicy policy(a, 30);
  const Eigen::VectorXd theta = policy.theta() + randomVector(policy.numParameters(), 31, 0.1);
  const TrpoBatch batch = batchAt(policy, theta, 400, 2, 32);
  for (FisherKind kind : {FisherKind::kAnalytic, FisherKind::kEmpirical}) {
    FisherSettings settings;
    settings.kind = kind;
    settings.subsample = 0.5;
    FisherVectorProduct exact(policy, theta, batch, settings);
    FisherVectorProductF single(policy, theta, batch, settings);
    ASSERT_EQ(exact.states(), single.states());
    const Eigen::VectorXd v = randomVector(policy.numParameters(), 33);
    Eigen::VectorXd x, y;
    exact.apply(v, &x);
    single.apply(v, &y);
    EXPECT_LT((x - y).norm() / x.norm(), 1e-5);
    // Far beyond float's range: v / max|v_i| is what runs in float.
    single.apply(1e200 * v, &y);
    EXPECT_LT((x - y / 1e200).norm() / x.norm(), 1e-5);
  }
}

TEST(Fisher, DampingIsAddedOnceAsDampingTimesV) {
  const StochasticPolicy policy(architecture("gaussian", {5}), 10);
  const TrpoBatch batch = batchAt(policy, policy.theta(), 20, 1, 11);
  FisherSettings settings;
  settings.damping = 0.0;
  FisherVectorProduct plain(policy, policy.theta(), batch, settings);
  settings.damping = 0.25;
  FisherVectorProduct damped(policy, policy.theta(), batch, settings);
  const Eigen::VectorXd v = randomVector(policy.numParameters(), 12);
  Eigen::VectorXd a, b;
  plain.apply(v, &a);
  damped.apply(v, &b);
  EXPECT_LT((b - a - 0.25 * v).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Fisher, SubsampleIsDeterministicAndTheProductUsesOnlyThoseStates) {
  const std::vector<int> a = subsampleIndices(1000, 0.1, 5);
  EXPECT_EQ(a.size(), 100u);
  EXPECT_EQ(a, subsampleIndices(1000, 0.1, 5));
  EXPECT_NE(a, subsampleIndices(1000, 0.1, 6));
  EXPECT_EQ(std::set<int>(a.begin(), a.end()).size(), 100u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_GE(a.front(), 0);
  EXPECT_LT(a.back(), 1000);
  EXPECT_EQ(subsampleIndices(7, 0.01, 1).size(), 1u);
  EXPECT_EQ(subsampleIndices(7, 1.0, 1).size(), 7u);
  EXPECT_THROW(subsampleIndices(7, 0.0, 1), std::invalid_argument);
  EXPECT_THROW(subsampleIndices(7, 1.5, 1), std::invalid_argument);

  // The 10% product equals the full product over a batch of just those states.
  const StochasticPolicy policy(architecture("categorical", {4}), 13);
  const TrpoBatch batch = batchAt(policy, policy.theta(), 50, 1, 14);
  FisherSettings settings;
  settings.seed = 3;
  FisherVectorProduct sub(policy, policy.theta(), batch, settings);
  ASSERT_EQ(sub.states().size(), 5u);
  TrpoBatch picked = batch;
  picked.observations.resize(3, 5);
  for (int i = 0; i < 5; ++i) picked.observations.col(i) = batch.observations.col(sub.states()[i]);
  settings.subsample = 1.0;
  FisherVectorProduct full(policy, policy.theta(), picked, settings);
  const Eigen::VectorXd v = randomVector(policy.numParameters(), 15);
  Eigen::VectorXd x, y;
  sub.apply(v, &x);
  full.apply(v, &y);
  EXPECT_LT(relativeError(x, y), 1e-14);
}

TEST_P(FisherTest, BlocksOnThreadsSumTheProductsOfTheirStates) {
  for (const FisherKind kind : {FisherKind::kAnalytic, FisherKind::kEmpirical}) {
    const StochasticPolicy policy(architecture(GetParam(), {5}), 21);
    const TrpoBatch batch = batchAt(policy, policy.theta(), 50, 2, 22);
    FisherSettings settings;
    settings.kind = kind;
    settings.subsample = 0.5;  // 25 states: blocks of 8, 8 and 9
    settings.seed = 4;
    settings.blocks = 3;
    FisherVectorProduct blocked(policy, policy.theta(), batch, settings);
    const std::vector<int>& states = blocked.states();
    ASSERT_EQ(states.size(), 25u);
    const Eigen::VectorXd v = randomVector(policy.numParameters(), 23);
    Eigen::VectorXd x;
    blocked.apply(v, &x);

    // Each block's states as a batch of their own, one pass each, without damping.
    Eigen::VectorXd expected = settings.damping * v;
    FisherSettings one = settings;
    one.subsample = 1.0;
    one.damping = 0.0;
    one.blocks = 1;
    const int k = batch.actions_per_state;
    for (const auto& [first, count] : {std::pair{0, 8}, std::pair{8, 8}, std::pair{16, 9}}) {
      TrpoBatch part = batch;
      part.observations.resize(batch.observations.rows(), count);
      part.actions.resize(batch.actions.rows(), count * k);
      for (int i = 0; i < count; ++i) {
        part.observations.col(i) = batch.observations.col(states[first + i]);
        part.actions.middleCols(i * k, k) = batch.actions.middleCols(states[first + i] * k, k);
      }
      FisherVectorProduct alone(policy, policy.theta(), part, one);
      Eigen::VectorXd y;
      alone.apply(v, &y);
      expected += (count / 25.0) * y;
    }
    EXPECT_LT(relativeError(x, expected), 1e-13);

    // The same number of blocks gives the same bits, whatever the threads' timing.
    for (int repeat = 0; repeat < 20; ++repeat) {
      FisherVectorProduct again(policy, policy.theta(), batch, settings);
      Eigen::VectorXd z;
      again.apply(v, &z);
      blocked.apply(v, &x);
      ASSERT_EQ(z, x);
    }
    // More blocks than states: one state per block.
    settings.blocks = 40;
    FisherVectorProduct many(policy, policy.theta(), batch, settings);
    Eigen::VectorXd w;
    many.apply(v, &w);
    EXPECT_LT(relativeError(w, expected), 1e-13);
  }
}

TEST(Fisher, ConjugateGradientOverTheProductAllocatesNothingPerIteration) {
  PolicyArchitecture a = architecture("gaussian", {64, 64});
  a.observation_size = 11;
  a.action_size = 3;
  const StochasticPolicy policy(a, 16);
  const TrpoBatch batch = batchAt(policy, policy.theta(), 5000, 1, 17);
  FisherVectorProduct exact(policy, policy.theta(), batch, FisherSettings{});
  FisherVectorProductF single(policy, policy.theta(), batch, FisherSettings{});
  FisherSettings two_blocks;
  two_blocks.blocks = 2;
  FisherVectorProductF threaded(policy, policy.theta(), batch, two_blocks);
  const Eigen::VectorXd g = randomVector(policy.numParameters(), 18);
  for (const LinearOperator& op : {exact.asOperator(), single.asOperator(), threaded.asOperator()}) {
    Eigen::VectorXd out;
    op(g, &out);  // first call sizes the scratch
    {
      AllocationCounter counter;
      op(g, &out);
      EXPECT_EQ(counter.count(), 0);
    }
    ConjugateGradientSettings settings;
    settings.residual_tolerance = 0.0;
    ConjugateGradientResult result;
    conjugateGradient(op, g, settings, &result);
    long allocations[2];
    for (int i = 0; i < 2; ++i) {
      settings.max_iterations = i == 0 ? 1 : 10;
      AllocationCounter counter;
      conjugateGradient(op, g, settings, &result);
      allocations[i] = counter.count();
    }
    EXPECT_EQ(allocations[0], allocations[1]);
  }
}

TEST(Fisher, RejectsBadSettings) {
  const StochasticPolicy policy(architecture("gaussian", {}), 19);
  const TrpoBatch batch = batchAt(policy, policy.theta(), 10, 1, 20);
  FisherSettings settings;
  settings.damping = -1.0;
  EXPECT_THROW(FisherVectorProduct(policy, policy.theta(), batch, settings), std::invalid_argument);
  settings = FisherSettings{};
  settings.subsample = 0.0;
  EXPECT_THROW(FisherVectorProduct(policy, policy.theta(), batch, settings), std::invalid_argument);
  settings = FisherSettings{};
  settings.blocks = 0;
  EXPECT_THROW(FisherVectorProduct(policy, policy.theta(), batch, settings), std::invalid_argument);
  EXPECT_THROW(FisherVectorProduct(policy, Eigen::VectorXd::Zero(2), batch, FisherSettings{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
