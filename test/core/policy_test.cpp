#include "trpo_ros/core/policy.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "numerical_checks.h"

namespace trpo_ros {
namespace {

using testing::AllocationCounter;
using testing::finiteDifferenceDirectional;
using testing::finiteDifferenceGradient;
using testing::randomMatrix;
using testing::randomVector;
using testing::relativeError;

PolicyArchitecture gaussianArchitecture() {
  PolicyArchitecture a;
  a.distribution = "gaussian";
  a.observation_size = 4;
  a.action_size = 2;
  a.hidden_sizes = {5};
  a.initial_log_std = -0.5;
  return a;
}

PolicyArchitecture categoricalArchitecture() {
  PolicyArchitecture a;
  a.distribution = "categorical";
  a.observation_size = 4;
  a.action_size = 3;
  a.hidden_sizes = {5, 4};
  return a;
}

TEST(StochasticPolicy, GaussianThetaIsNetworkThenLogStd) {
  const StochasticPolicy policy(gaussianArchitecture(), 7);
  EXPECT_EQ(policy.numNetworkParameters(), 4 * 5 + 5 + 5 * 2 + 2);
  EXPECT_EQ(policy.numParameters(), policy.numNetworkParameters() + 2);
  EXPECT_EQ(policy.actionSize(), 2);
  EXPECT_EQ(policy.distributionSize(), 4);
  EXPECT_EQ(policy.noiseSize(), 2);
  EXPECT_FALSE(policy.isDiscrete());
  EXPECT_EQ(policy.theta().tail(2), Eigen::VectorXd::Constant(2, -0.5));
  EXPECT_EQ(StochasticPolicy(gaussianArchitecture(), 7).theta(), policy.theta());
  EXPECT_NE(StochasticPolicy(gaussianArchitecture(), 8).theta(), policy.theta());

  const Eigen::MatrixXd obs = randomMatrix(4, 3, 1);
  Eigen::MatrixXd params, mean;
  policy.distributions(policy.theta(), obs, &params);
  policy.network().forward(policy.theta().head(policy.numNetworkParameters()), obs, &mean);
  EXPECT_EQ(params.topRows(2), mean);
  EXPECT_EQ(params.bottomRows(2), Eigen::MatrixXd::Constant(2, 3, -0.5));
  // The output layer starts small (row norm 0.01): means near 0.
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 0.05);
}

TEST(StochasticPolicy, CategoricalHasNoLogStd) {
  const StochasticPolicy policy(categoricalArchitecture());
  EXPECT_EQ(policy.numParameters(), policy.numNetworkParameters());
  EXPECT_EQ(policy.actionSize(), 1);
  EXPECT_EQ(policy.distributionSize(), 3);
  EXPECT_EQ(policy.noiseSize(), 1);
  EXPECT_TRUE(policy.isDiscrete());
}

TEST(StochasticPolicy, RejectsBadArchitecturesAndTheta) {
  PolicyArchitecture a = gaussianArchitecture();
  a.distribution = "poisson";
  EXPECT_THROW(StochasticPolicy{a}, std::invalid_argument);
  a = gaussianArchitecture();
  a.observation_size = 0;
  EXPECT_THROW(StochasticPolicy{a}, std::invalid_argument);
  StochasticPolicy policy(gaussianArchitecture());
  EXPECT_THROW(policy.setTheta(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  Eigen::VectorXd theta = policy.theta();
  theta(0) = std::nan("");
  EXPECT_THROW(policy.setTheta(theta), std::invalid_argument);
}

class PolicyProducts : public ::testing::TestWithParam<PolicyArchitecture> {};

TEST_P(PolicyProducts, JvpAndVjpOfDistributionParametersMatchFiniteDifferences) {
  const StochasticPolicy policy(GetParam(), 3);
  const Eigen::VectorXd theta = policy.theta() + randomVector(policy.numParameters(), 2, 0.5);
  const Eigen::MatrixXd obs = randomMatrix(4, 6, 3);
  const auto params_at = [&](const Eigen::VectorXd& t) {
    Eigen::MatrixXd p;
    policy.distributions(t, obs, &p);
    return p;
  };
  PolicyWorkspace ws;
  Eigen::MatrixXd params, jv;
  policy.distributions(theta, obs, &ws, &params);
  EXPECT_EQ(params, params_at(theta));

  const Eigen::VectorXd v = randomVector(policy.numParameters(), 4);
  policy.distributionJvp(theta, v, &ws, &jv);
  EXPECT_LT(relativeError(jv, finiteDifferenceDirectional(params_at, theta, v)), 1e-7);

  const Eigen::MatrixXd c = randomMatrix(policy.distributionSize(), 6, 5);
  Eigen::VectorXd jtc;
  policy.distributionVjp(theta, c, &ws, &jtc);
  const Eigen::VectorXd fd = finiteDifferenceGradient(
      [&](const Eigen::VectorXd& t) { return (params_at(t).array() * c.array()).sum(); }, theta);
  EXPECT_LT(relativeError(jtc, fd), 1e-7);
}

TEST_P(PolicyProducts, SinglePrecisionProductsAgreeWithDouble) {
  const StochasticPolicy policy(GetParam(), 6);
  const Eigen::VectorXd theta = policy.theta() + randomVector(policy.numParameters(), 7, 0.5);
  const Eigen::MatrixXd obs = randomMatrix(4, 20, 8);
  const Eigen::VectorXd v = randomVector(policy.numParameters(), 9);
  const Eigen::MatrixXd c = randomMatrix(policy.distributionSize(), 20, 10);
  PolicyWorkspace ws;
  PolicyWorkspaceF ws_f;
  Eigen::MatrixXd params, jv;
  Eigen::MatrixXf params_f, jv_f;
  Eigen::VectorXd jtc;
  Eigen::VectorXf jtc_f;
  policy.distributions(theta, obs, &ws, &params);
  policy.distributionJvp(theta, v, &ws, &jv);
  policy.distributionVjp(theta, c, &ws, &jtc);
  const Eigen::VectorXf theta_f = theta.cast<float>();
  policy.distributions(theta_f, obs.cast<float>(), &ws_f, &params_f);
  policy.distributionJvp(theta_f, v.cast<float>(), &ws_f, &jv_f);
  policy.distributionVjp(theta_f, c.cast<float>(), &ws_f, &jtc_f);
  EXPECT_LT(relativeError(params_f.cast<double>(), params), 1e-5);
  EXPECT_LT(relativeError(jv_f.cast<double>(), jv), 1e-5);
  EXPECT_LT(relativeError(jtc_f.cast<double>(), jtc), 1e-5);
}

INSTANTIATE_TEST_SUITE_P(BothDistributions, PolicyProducts,
                         ::testing::Values(gaussianArchitecture(), categoricalArchitecture()));

TEST(StochasticPolicy, ActNormalisesTheRawObservationAndSamplesWithTheGivenNoise) {
  StochasticPolicy policy(gaussianArchitecture(), 5);
  policy.setTheta(policy.theta() + randomVector(policy.numParameters(), 6, 0.3));
  policy.normalizer().update(randomMatrix(4, 50, 7, 4.0));
  const Eigen::VectorXd raw = randomVector(4, 8, 3.0);
  Eigen::VectorXd normalized;
  policy.normalizer().normalize(raw, &normalized);
  Eigen::MatrixXd expected;
  policy.distributions(policy.theta(), normalized, &expected);

  Eigen::VectorXd noise(2), distribution(4), action(2), mean(2);
  noise << 0.3, -1.2;
  policy.act(raw, noise, distribution, action);
  EXPECT_LT(relativeError(distribution, expected.col(0)), 1e-15);
  EXPECT_NEAR(action(0), expected(0, 0) + std::exp(expected(2, 0)) * 0.3, 1e-14);
  EXPECT_NEAR(action(1), expected(1, 0) + std::exp(expected(3, 0)) * -1.2, 1e-14);
  policy.meanAction(raw, mean);
  EXPECT_LT(relativeError(mean, expected.col(0).head(2)), 1e-15);
}

TEST(StochasticPolicy, CategoricalActAndArgmax) {
  StochasticPolicy policy(categoricalArchitecture(), 5);
  policy.setTheta(randomVector(policy.numParameters(), 9, 1.0));
  const Eigen::VectorXd raw = randomVector(4, 10);
  Eigen::VectorXd distribution(3), action(1), noise(1), mode(1);
  noise << 0.0;  // u = 0 picks the first action with positive probability: action 0
  policy.act(raw, noise, distribution, action);
  EXPECT_EQ(action(0), 0.0);
  noise << 0.999999999;
  policy.act(raw, noise, distribution, action);
  EXPECT_EQ(action(0), 2.0);
  Eigen::Index argmax = 0;
  distribution.maxCoeff(&argmax);
  policy.meanAction(raw, mode);
  EXPECT_EQ(mode(0), static_cast<double>(argmax));
}

TEST(StochasticPolicy, ActAllocatesNothing) {
  PolicyArchitecture a = gaussianArchitecture();
  a.hidden_sizes = {64, 64};
  StochasticPolicy policy(a, 1);
  const Eigen::VectorXd raw = randomVector(4, 11);
  const Eigen::VectorXd noise = randomVector(2, 12);
  Eigen::VectorXd distribution(4), action(2);
  Eigen::MatrixXd actions(2, 10);
  AllocationCounter counter;
  for (int i = 0; i < 10; ++i) {
    policy.act(raw, noise, distribution, actions.col(i));
    policy.meanAction(raw, action);
  }
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
