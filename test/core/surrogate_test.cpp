#include "trpo_ros/core/surrogate.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "numerical_checks.h"

namespace trpo_ros {
namespace {

using testing::finiteDifferenceGradient;
using testing::randomMatrix;
using testing::randomVector;
using testing::relativeError;

/// S states, K actions each, sampled from the old distribution with a fixed seed.
TrpoBatch makeBatch(const Distribution& dist, SurrogateKind kind, int states, int k,
                    std::uint64_t seed) {
  TrpoBatch batch;
  batch.surrogate = kind;
  batch.actions_per_state = k;
  batch.observations = Eigen::MatrixXd::Zero(1, states);  // unused by the surrogate itself
  batch.old_distributions = randomMatrix(dist.paramSize(), states, seed, 0.8);
  batch.actions.resize(dist.actionSize(), states * k);
  std::mt19937_64 engine(seed + 1);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Eigen::VectorXd noise(dist.noiseSize());
  for (int j = 0; j < states * k; ++j) {
    if (kind == SurrogateKind::kVineAllActions) {
      batch.actions(0, j) = j % k;  // every action once per state
      continue;
    }
    for (int i = 0; i < noise.size(); ++i) {
      noise(i) = dist.isDiscrete() ? uniform(engine) : normal(engine);
    }
    dist.sample(batch.old_distributions.col(j / k), noise, batch.actions.col(j));
  }
  batch.advantages = randomVector(states * k, seed + 2, 2.0);
  return batch;
}

struct Case {
  std::string distribution;
  SurrogateKind kind;
  int k;
};

class SurrogateGradient : public ::testing::TestWithParam<Case> {};

TEST_P(SurrogateGradient, MatchesFiniteDifferencesAwayFromTheOldPolicy) {
  const Case c = GetParam();
  const auto dist = makeDistribution(c.distribution, 3);
  const TrpoBatch batch = makeBatch(*dist, c.kind, 7, c.k, 11);
  const Surrogate surrogate(*dist, batch);
  const Eigen::MatrixXd params =
      batch.old_distributions + randomMatrix(dist->paramSize(), 7, 12, 0.3);
  Eigen::MatrixXd gradient;
  const double value = surrogate.valueAndGradient(params, &gradient);
  EXPECT_DOUBLE_EQ(value, surrogate.value(params));
  const Eigen::Map<const Eigen::VectorXd> flat(params.data(), params.size());
  const Eigen::VectorXd fd = finiteDifferenceGradient(
      [&](const Eigen::VectorXd& p) {
        return surrogate.value(
            Eigen::Map<const Eigen::MatrixXd>(p.data(), params.rows(), params.cols()));
      },
      flat);
  EXPECT_LT(relativeError(Eigen::Map<const Eigen::VectorXd>(gradient.data(), gradient.size()), fd),
            1e-8);
}

INSTANTIATE_TEST_SUITE_P(AllKinds, SurrogateGradient,
                         ::testing::Values(Case{"gaussian", SurrogateKind::kSinglePath, 1},
                                           Case{"categorical", SurrogateKind::kSinglePath, 1},
                                           Case{"categorical", SurrogateKind::kVineAllActions, 3},
                                           Case{"gaussian", SurrogateKind::kVineSelfNormalized, 4},
                                           Case{"categorical", SurrogateKind::kVineSelfNormalized,
                                                4}));

TEST(Surrogate, ValuesAtTheOldPolicyAreTheEstimatorsByHand) {
  const DiagonalGaussian gaussian(2);
  const TrpoBatch single = makeBatch(gaussian, SurrogateKind::kSinglePath, 9, 1, 20);
  // Eq. 14: every ratio is 1, so L = mean advantage.
  EXPECT_NEAR(Surrogate(gaussian, single).value(single.old_distributions), single.advantages.mean(),
              1e-14);

  const TrpoBatch vine = makeBatch(gaussian, SurrogateKind::kVineSelfNormalized, 5, 4, 21);
  // Eq. 16: equal weights, so L_s = mean_k Q_{s,k}, and L = mean of all Q.
  EXPECT_NEAR(Surrogate(gaussian, vine).value(vine.old_distributions), vine.advantages.mean(),
              1e-14);

  const Categorical categorical(3);
  const TrpoBatch all = makeBatch(categorical, SurrogateKind::kVineAllActions, 4, 3, 22);
  // Eq. 15: sum_k pi(k|s) Q_{s,k}, averaged over states.
  double expected = 0.0;
  for (int s = 0; s < 4; ++s) {
    const Eigen::VectorXd z = all.old_distributions.col(s);
    const Eigen::VectorXd pi = z.array().exp() / z.array().exp().sum();
    for (int k = 0; k < 3; ++k) {
      expected += pi(static_cast<int>(all.actions(0, 3 * s + k))) * all.advantages(3 * s + k);
    }
  }
  EXPECT_NEAR(Surrogate(categorical, all).value(all.old_distributions), expected / 4, 1e-14);
}

TEST(Surrogate, SelfNormalisedEstimatorIgnoresAConstantAddedToQ) {
  const DiagonalGaussian gaussian(2);
  TrpoBatch batch = makeBatch(gaussian, SurrogateKind::kVineSelfNormalized, 6, 4, 30);
  const Eigen::MatrixXd params = batch.old_distributions + randomMatrix(4, 6, 31, 0.3);
  Eigen::MatrixXd g1, g2;
  const double v1 = Surrogate(gaussian, batch).valueAndGradient(params, &g1);
  batch.advantages.array() += 100.0;
  const double v2 = Surrogate(gaussian, batch).valueAndGradient(params, &g2);
  EXPECT_NEAR(v2 - v1, 100.0, 1e-10);
  EXPECT_LT((g1 - g2).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(Surrogate, RejectsBatchesThatDoNotFit) {
  const DiagonalGaussian gaussian(2);
  const Categorical categorical(3);
  TrpoBatch batch = makeBatch(gaussian, SurrogateKind::kSinglePath, 5, 1, 40);
  batch.advantages.resize(4);
  EXPECT_THROW(Surrogate(gaussian, batch), std::invalid_argument);
  batch = makeBatch(gaussian, SurrogateKind::kSinglePath, 5, 1, 40);
  batch.advantages(2) = std::nan("");
  EXPECT_THROW(Surrogate(gaussian, batch), std::invalid_argument);
  batch = makeBatch(gaussian, SurrogateKind::kSinglePath, 5, 1, 40);
  batch.actions_per_state = 5;
  EXPECT_THROW(Surrogate(gaussian, batch), std::invalid_argument);
  // Eq. 15 needs a categorical policy and each action exactly once per state.
  batch = makeBatch(gaussian, SurrogateKind::kVineSelfNormalized, 5, 3, 41);
  batch.surrogate = SurrogateKind::kVineAllActions;
  EXPECT_THROW(Surrogate(gaussian, batch), std::invalid_argument);
  batch = makeBatch(categorical, SurrogateKind::kVineAllActions, 5, 3, 42);
  EXPECT_NO_THROW(Surrogate(categorical, batch));
  batch.actions(0, 4) = batch.actions(0, 3);
  EXPECT_THROW(Surrogate(categorical, batch), std::invalid_argument);
  // Surrogate keeps a reference to its batch: a named one (a temporary would dangle,
  // found by the sanitized build's stack-use-after-scope report).
  const TrpoBatch single = makeBatch(categorical, SurrogateKind::kSinglePath, 5, 1, 43);
  const Surrogate ok(categorical, single);
  EXPECT_THROW(ok.value(Eigen::MatrixXd::Zero(3, 4)), std::invalid_argument);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
