#include "trpo_ros/core/distribution.h"

#include <cmath>
#include <memory>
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

// Random parameters and valid actions for either distribution.
struct Samples {
  Eigen::MatrixXd params;
  Eigen::MatrixXd actions;
};

Samples makeSamples(const Distribution& dist, int n, std::uint64_t seed) {
  Samples s;
  s.params = randomMatrix(dist.paramSize(), n, seed, 1.0);
  s.actions = randomMatrix(dist.actionSize(), n, seed + 1, 2.0);
  if (dist.isDiscrete()) {
    for (int j = 0; j < n; ++j) s.actions(0, j) = j % dist.paramSize();
  }
  return s;
}

class DistributionTest : public ::testing::TestWithParam<std::string> {
 protected:
  std::shared_ptr<const Distribution> dist_ = makeDistribution(GetParam(), 3);
};

TEST_P(DistributionTest, LogProbGradientMatchesFiniteDifferences) {
  const Samples s = makeSamples(*dist_, 5, 1);
  Eigen::MatrixXd gradient;
  dist_->logProbGradient(s.params, s.actions, &gradient);
  for (int n = 0; n < 5; ++n) {
    const Eigen::VectorXd fd = finiteDifferenceGradient(
        [&](const Eigen::VectorXd& p) {
          Eigen::VectorXd lp;
          dist_->logProb(p, s.actions.col(n), &lp);
          return lp(0);
        },
        s.params.col(n));
    EXPECT_LT(relativeError(gradient.col(n), fd), 1e-8) << "sample " << n;
  }
}

TEST_P(DistributionTest, KlIsZeroAtItselfPositiveElsewhereAndItsGradientMatches) {
  const Samples s = makeSamples(*dist_, 5, 2);
  const Eigen::MatrixXd other = s.params + randomMatrix(dist_->paramSize(), 5, 3, 0.5);
  Eigen::VectorXd kl;
  dist_->kl(s.params, s.params, &kl);
  EXPECT_LT(kl.cwiseAbs().maxCoeff(), 1e-14);
  dist_->kl(s.params, other, &kl);
  EXPECT_GT(kl.minCoeff(), 0.0);

  Eigen::MatrixXd gradient;
  dist_->klGradient(s.params, other, &gradient);
  for (int n = 0; n < 5; ++n) {
    const Eigen::VectorXd fd = finiteDifferenceGradient(
        [&](const Eigen::VectorXd& q) {
          Eigen::VectorXd value;
          dist_->kl(s.params.col(n), q, &value);
          return value(0);
        },
        other.col(n));
    EXPECT_LT(relativeError(gradient.col(n), fd), 1e-8) << "sample " << n;
  }
  dist_->klGradient(s.params, s.params, &gradient);
  EXPECT_LT(gradient.cwiseAbs().maxCoeff(), 1e-14);
}

TEST_P(DistributionTest, FisherIsTheHessianOfKlAtItself) {
  const Eigen::VectorXd p = randomVector(dist_->paramSize(), 4);
  const Eigen::MatrixXd m = dist_->fisherMatrix(p);
  // Column i of the Hessian: central difference of the KL gradient along e_i at q = p.
  Eigen::MatrixXd hessian(p.size(), p.size());
  const double h = 1e-5;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    Eigen::VectorXd up = p, down = p;
    up(i) += h;
    down(i) -= h;
    Eigen::MatrixXd g_up, g_down;
    dist_->klGradient(p, up, &g_up);
    dist_->klGradient(p, down, &g_down);
    hessian.col(i) = (g_up - g_down) / (2 * h);
  }
  EXPECT_LT(relativeError(m, hessian), 1e-8);

  // fisherProduct applies the same matrix per sample.
  const Samples s = makeSamples(*dist_, 4, 5);
  const Eigen::MatrixXd v = randomMatrix(dist_->paramSize(), 4, 6);
  Eigen::MatrixXd mv;
  dist_->fisherProduct(s.params, v, &mv);
  for (int n = 0; n < 4; ++n) {
    EXPECT_LT(relativeError(mv.col(n), dist_->fisherMatrix(s.params.col(n)) * v.col(n)), 1e-14);
  }
  Eigen::MatrixXf mv_f;
  dist_->fisherProduct(s.params.cast<float>(), v.cast<float>(), &mv_f);
  EXPECT_LT(relativeError(mv_f.cast<double>(), mv), 1e-6);
}

TEST_P(DistributionTest, ClosedFormKlAndEntropyAgreeWithMonteCarlo) {
  Eigen::VectorXd p(dist_->paramSize()), q(dist_->paramSize());
  p = randomVector(dist_->paramSize(), 7, 0.8);
  q = p + randomVector(dist_->paramSize(), 8, 0.6);
  std::mt19937_64 engine(9);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int samples = 200000;
  Eigen::MatrixXd actions(dist_->actionSize(), samples);
  Eigen::VectorXd noise(dist_->noiseSize());
  for (int j = 0; j < samples; ++j) {
    for (int i = 0; i < noise.size(); ++i) {
      noise(i) = dist_->isDiscrete() ? uniform(engine) : normal(engine);
    }
    dist_->sample(p, noise, actions.col(j));
  }
  Eigen::VectorXd log_p, log_q, kl, entropy;
  dist_->logProb(p.replicate(1, samples), actions, &log_p);
  dist_->logProb(q.replicate(1, samples), actions, &log_q);
  dist_->kl(p, q, &kl);
  dist_->entropy(p, &entropy);
  // Standard error of these means is a few 1e-3 at this sample size.
  EXPECT_NEAR((log_p - log_q).mean(), kl(0), 0.02);
  EXPECT_NEAR(-log_p.mean(), entropy(0), 0.02);
}

TEST_P(DistributionTest, RejectsMismatchedSizes) {
  Eigen::VectorXd out;
  Eigen::MatrixXd m;
  const Eigen::MatrixXd p = Eigen::MatrixXd::Zero(dist_->paramSize(), 2);
  EXPECT_THROW(dist_->logProb(Eigen::MatrixXd::Zero(dist_->paramSize() + 1, 2),
                              Eigen::MatrixXd::Zero(dist_->actionSize(), 2), &out),
               std::invalid_argument);
  EXPECT_THROW(dist_->logProb(p, Eigen::MatrixXd::Zero(dist_->actionSize(), 3), &out),
               std::invalid_argument);
  EXPECT_THROW(dist_->kl(p, Eigen::MatrixXd::Zero(dist_->paramSize(), 3), &out),
               std::invalid_argument);
  EXPECT_THROW(dist_->fisherProduct(p, Eigen::MatrixXd::Zero(dist_->paramSize(), 1), &m),
               std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Both, DistributionTest, ::testing::Values("gaussian", "categorical"));

TEST(DiagonalGaussian, LogProbIsTheProductOfUnivariateNormals) {
  const DiagonalGaussian dist(2);
  Eigen::VectorXd p(4);
  p << 0.5, -1.0, std::log(2.0), std::log(0.5);
  Eigen::VectorXd a(2);
  a << 1.5, -1.25;
  Eigen::VectorXd lp;
  dist.logProb(p, a, &lp);
  const auto normal = [](double x, double mu, double sigma) {
    return std::exp(-0.5 * std::pow((x - mu) / sigma, 2)) / (sigma * std::sqrt(2 * M_PI));
  };
  EXPECT_NEAR(lp(0), std::log(normal(1.5, 0.5, 2.0) * normal(-1.25, -1.0, 0.5)), 1e-12);
}

TEST(DiagonalGaussian, SampleIsMeanPlusStdTimesNoise) {
  const DiagonalGaussian dist(2);
  Eigen::VectorXd p(4), noise(2), a(2), mode(2);
  p << 0.5, -1.0, std::log(2.0), std::log(0.5);
  noise << 1.0, -2.0;
  dist.sample(p, noise, a);
  EXPECT_DOUBLE_EQ(a(0), 0.5 + 2.0 * 1.0);
  EXPECT_DOUBLE_EQ(a(1), -1.0 + 0.5 * -2.0);
  dist.mode(p, mode);
  EXPECT_EQ(mode, p.head(2));
  EXPECT_THROW(dist.sample(p, Eigen::VectorXd::Zero(3), a), std::invalid_argument);
}

TEST(Categorical, InverseCdfSampleFollowsTheProbabilities) {
  const Categorical dist(3);
  Eigen::VectorXd logits(3), a(1);
  logits << std::log(0.2), std::log(0.5), std::log(0.3);
  const auto draw = [&](double u) {
    Eigen::VectorXd noise(1);
    noise << u;
    dist.sample(logits, noise, a);
    return static_cast<int>(a(0));
  };
  EXPECT_EQ(draw(0.0), 0);
  EXPECT_EQ(draw(0.19), 0);
  EXPECT_EQ(draw(0.21), 1);
  EXPECT_EQ(draw(0.69), 1);
  EXPECT_EQ(draw(0.71), 2);
  EXPECT_EQ(draw(0.999999), 2);
  EXPECT_THROW(draw(1.0), std::invalid_argument);
  EXPECT_THROW(draw(-0.1), std::invalid_argument);
  dist.mode(logits, a);
  EXPECT_EQ(a(0), 1.0);
}

TEST(Categorical, LogProbsAreNormalisedAndActionsMustBeIndices) {
  const Categorical dist(4);
  const Eigen::VectorXd logits = randomVector(4, 10, 3.0);
  Eigen::MatrixXd actions(1, 4);
  actions << 0, 1, 2, 3;
  Eigen::VectorXd lp;
  dist.logProb(logits.replicate(1, 4), actions, &lp);
  EXPECT_NEAR(lp.array().exp().sum(), 1.0, 1e-14);
  Eigen::MatrixXd bad(1, 1);
  bad << 1.5;
  EXPECT_THROW(dist.logProb(logits, bad, &lp), std::invalid_argument);
  bad << 4;
  EXPECT_THROW(dist.logProb(logits, bad, &lp), std::invalid_argument);
  // Large logits stay finite (log-sum-exp is shifted).
  Eigen::VectorXd big(4);
  big << 1000, 999, -1000, 0;
  dist.logProb(big, Eigen::MatrixXd::Zero(1, 1), &lp);
  EXPECT_NEAR(lp(0), -std::log(1 + std::exp(-1.0)), 1e-12);
}

TEST(MakeDistribution, KnowsTwoNames) {
  EXPECT_EQ(makeDistribution("gaussian", 2)->paramSize(), 4);
  EXPECT_EQ(makeDistribution("categorical", 5)->paramSize(), 5);
  EXPECT_EQ(makeDistribution("categorical", 5)->actionSize(), 1);
  EXPECT_THROW(makeDistribution("beta", 2), std::invalid_argument);
  EXPECT_THROW(makeDistribution("categorical", 1), std::invalid_argument);
  EXPECT_THROW(makeDistribution("gaussian", 0), std::invalid_argument);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
