#include "trpo_ros/core/derivative_free.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "numerical_checks.h"

namespace trpo_ros {
namespace {

using Objective = std::function<double(const Eigen::VectorXd&)>;

// Runs ask/tell with score = -f(candidate) until f(mean) < target or the budget is
// spent; returns the generations used.
template <typename Optimizer>
int minimise(Optimizer* optimizer, const Objective& f, double target, int max_generations) {
  for (int g = 0; g < max_generations; ++g) {
    if (f(optimizer->mean()) < target) return g;
    const Eigen::MatrixXd& x = optimizer->ask();
    Eigen::VectorXd scores(x.cols());
    for (Eigen::Index k = 0; k < x.cols(); ++k) scores(k) = -f(x.col(k));
    optimizer->tell(scores);
  }
  return max_generations;
}

Eigen::MatrixXd randomRotation(int n, std::uint64_t seed) {
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(testing::randomMatrix(n, n, seed));
  return qr.householderQ();
}

// f(x) = sum_i 10^(4 i / (n - 1)) (R x)_i^2: condition number 1e4, axes rotated.
struct RotatedEllipsoid {
  explicit RotatedEllipsoid(int n) : rotation(randomRotation(n, 11)), scale(n) {
    for (int i = 0; i < n; ++i) scale(i) = std::pow(1e4, static_cast<double>(i) / (n - 1));
  }
  double operator()(const Eigen::VectorXd& x) const {
    return (scale.array() * (rotation * x).array().square()).sum();
  }
  Eigen::MatrixXd hessian() const {
    return 2.0 * rotation.transpose() * scale.asDiagonal() * rotation;
  }
  Eigen::MatrixXd rotation;
  Eigen::VectorXd scale;
};

double rosenbrock(const Eigen::VectorXd& x) {
  double f = 0.0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i)
    f += 100.0 * std::pow(x(i + 1) - x(i) * x(i), 2) + std::pow(1.0 - x(i), 2);
  return f;
}

double sphere(const Eigen::VectorXd& x) { return x.squaredNorm(); }

// ---------------------------------------------------------------------------------------
// CMA-ES

TEST(CmaEs, DefaultsFollowTheTutorial) {
  const CmaEs small(Eigen::VectorXd::Zero(10), CmaEsSettings{}, 0);
  EXPECT_EQ(small.population(), 10);  // 4 + floor(3 ln 10)
  EXPECT_EQ(small.parents(), 5);
  // By hand: w'_i = ln 5.5 - ln i, i = 1..5; mu_eff = (sum w')^2 / sum w'^2 = 3.1672.
  EXPECT_NEAR(small.effectiveParents(), 3.1672, 1e-4);
  EXPECT_DOUBLE_EQ(small.sigma(), 0.5);
  const CmaEs large(Eigen::VectorXd::Zero(1200), CmaEsSettings{}, 0);
  EXPECT_EQ(large.population(), 25);  // 4 + floor(3 ln 1200) = 4 + 21
  CmaEsSettings settings;
  settings.population = 7;
  EXPECT_EQ(CmaEs(Eigen::VectorXd::Zero(3), settings, 0).population(), 7);
  EXPECT_EQ(CmaEs(Eigen::VectorXd::Zero(3), settings, 0).parents(), 3);
}

TEST(CmaEs, MinimisesARotatedEllipsoidAndLearnsItsInverseHessian) {
  const RotatedEllipsoid f(10);
  CmaEs es(Eigen::VectorXd::Ones(10), CmaEsSettings{}, 3);
  // Budget: 600 generations (6000 evaluations); this seed needs about 400.
  const int generations = minimise(&es, f, 1e-10, 600);
  EXPECT_LT(generations, 600);
  EXPECT_LT(f(es.mean()), 1e-10);
  EXPECT_LT(es.mean().norm(), 1e-5);
  // The adapted C is close to a multiple of the inverse Hessian: with C = L L^T, the
  // condition number of L^T H L is near 1 (it is 1e4 for C = I).
  const Eigen::MatrixXd l = es.covariance().llt().matrixL();
  const Eigen::VectorXd eig =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(l.transpose() * f.hessian() * l)
          .eigenvalues();
  EXPECT_LT(eig.maxCoeff() / eig.minCoeff(), 10.0);
  EXPECT_EQ(es.eigendecompositions(), es.generation());  // n = 10: every generation
}

TEST(CmaEs, StepSizeDoesNotDriftUnderRandomSelectionWithAnAdaptedCovariance) {
  // After the ellipsoid, C spans four decades. Under random scores the path p_sigma must
  // be measured in C^{-1/2} units (B <z>_w) for |p_sigma| ~ E|N(0,I)|, i.e. no drift of
  // log sigma; using <y>_w instead drifts by about -40 over these 300 generations. A
  // sound path still random-walks: 2.4 to 3.4 units, depending on the build's rounding.
  const RotatedEllipsoid f(10);
  CmaEs es(Eigen::VectorXd::Ones(10), CmaEsSettings{}, 3);
  minimise(&es, f, 1e-10, 600);
  const double start = es.sigma();
  double largest_drift = 0.0;
  for (int g = 0; g < 300; ++g) {
    es.ask();
    es.tell(testing::randomVector(es.population(), 1000 + g));
    largest_drift = std::max(largest_drift, std::abs(std::log(es.sigma() / start)));
  }
  EXPECT_LT(largest_drift, 6.0);
}

TEST(CmaEs, MinimisesRosenbrock) {
  CmaEs es(Eigen::VectorXd::Zero(10), CmaEsSettings{}, 0);
  // Budget: 1200 generations (12000 evaluations); this seed needs about 750.
  const int generations = minimise(&es, rosenbrock, 1e-10, 1200);
  EXPECT_LT(generations, 1200);
  EXPECT_LT((es.mean() - Eigen::VectorXd::Ones(10)).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(CmaEs, StepSizeGrowsOnASlopeAndShrinksAtAnOptimum) {
  // Maximising x_0 (a linear score): selection is consistent, p_sigma grows longer than
  // under random selection, and sigma increases geometrically.
  CmaEs slope(Eigen::VectorXd::Zero(5), CmaEsSettings{}, 4);
  for (int g = 0; g < 40; ++g) slope.tell(slope.ask().row(0).transpose());
  EXPECT_GT(slope.sigma(), 100.0 * 0.5);
  EXPECT_GT(slope.mean()(0), 10.0);
  CmaEs bowl(Eigen::VectorXd::Zero(5), CmaEsSettings{}, 4);
  minimise(&bowl, sphere, 0.0, 100);
  EXPECT_LT(bowl.sigma(), 1e-3);
}

TEST(CmaEs, EigendecompositionIsLazyInHighDimension) {
  // n = 1200 (the walker's paper network): 1 / (10 n (c_1 + c_mu)) ~ 10 generations.
  CmaEs es(Eigen::VectorXd::Ones(1200), CmaEsSettings{}, 1);
  for (int g = 0; g < 5; ++g) es.tell(-es.ask().colwise().squaredNorm().transpose());
  EXPECT_EQ(es.generation(), 5);
  EXPECT_EQ(es.eigendecompositions(), 0);
  EXPECT_LT(es.mean().squaredNorm(), 1200.0);  // descending the sphere from |1|^2 = 1200
}

TEST(CmaEs, AskAndTellAllocateNothingBetweenEigendecompositions) {
  CmaEs es(Eigen::VectorXd::Ones(100), CmaEsSettings{}, 2);
  Eigen::VectorXd scores(es.population());
  int tells_checked = 0;
  for (int g = 0; g < 6; ++g) {
    {
      testing::AllocationCounter counter;
      es.ask();
      EXPECT_EQ(counter.count(), 0) << "ask, generation " << g;
    }
    scores = -es.ask().colwise().squaredNorm().transpose();
    const int decompositions = es.eigendecompositions();
    testing::AllocationCounter counter;
    es.tell(scores);
    const long allocations = counter.count();
    if (es.eigendecompositions() == decompositions) {
      EXPECT_EQ(allocations, 0) << "tell, generation " << g;
      ++tells_checked;
    }
  }
  EXPECT_GE(tells_checked, 2);  // n = 100: a decomposition about every second generation
}

TEST(CmaEs, IsDeterministicGivenTheSeed) {
  const RotatedEllipsoid f(6);
  CmaEs a(Eigen::VectorXd::Ones(6), CmaEsSettings{}, 9);
  CmaEs b(Eigen::VectorXd::Ones(6), CmaEsSettings{}, 9);
  CmaEs other(Eigen::VectorXd::Ones(6), CmaEsSettings{}, 10);
  minimise(&a, f, 0.0, 30);
  minimise(&b, f, 0.0, 30);
  minimise(&other, f, 0.0, 30);
  EXPECT_EQ(a.mean(), b.mean());
  EXPECT_EQ(a.sigma(), b.sigma());
  EXPECT_EQ(a.covariance(), b.covariance());
  EXPECT_EQ(a.ask(), b.ask());
  EXPECT_NE(a.mean(), other.mean());
}

TEST(CmaEs, AskTellContract) {
  CmaEs es(Eigen::VectorXd::Constant(4, 2.0), CmaEsSettings{}, 5);
  CmaEs twin(Eigen::VectorXd::Constant(4, 2.0), CmaEsSettings{}, 5);
  EXPECT_THROW(es.tell(Eigen::VectorXd::Zero(es.population())), std::invalid_argument);
  const Eigen::MatrixXd first = es.ask();
  ASSERT_EQ(first.rows(), 4);
  ASSERT_EQ(first.cols(), es.population());
  EXPECT_EQ(es.ask(), first);  // asked again before tell: the same candidates
  EXPECT_EQ(&es.ask(), &es.ask());

  Eigen::VectorXd bad = Eigen::VectorXd::Zero(es.population());
  bad(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(es.tell(bad), std::invalid_argument);
  bad(2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(es.tell(bad), std::invalid_argument);
  EXPECT_THROW(es.tell(Eigen::VectorXd::Zero(es.population() + 1)), std::invalid_argument);
  try {
    es.tell(Eigen::VectorXd::Zero(3));
    FAIL() << "wrong size accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scores"), std::string::npos) << e.what();
  }
  // Rejected calls changed nothing: the same tell now gives what an untouched twin gives.
  EXPECT_EQ(es.generation(), 0);
  EXPECT_EQ(es.ask(), first);
  EXPECT_EQ(twin.ask(), first);
  const Eigen::VectorXd scores = -first.colwise().squaredNorm().transpose();
  es.tell(scores);
  twin.tell(scores);
  EXPECT_EQ(es.generation(), 1);
  EXPECT_EQ(es.mean(), twin.mean());
  EXPECT_EQ(es.sigma(), twin.sigma());
  EXPECT_NE(es.ask(), first);  // a new generation after tell
}

TEST(CmaEs, RejectsBadSettings) {
  const Eigen::VectorXd mean = Eigen::VectorXd::Zero(3);
  CmaEsSettings settings;
  settings.population = 1;
  EXPECT_THROW(CmaEs(mean, settings, 0), std::invalid_argument);
  settings.population = -4;
  EXPECT_THROW(CmaEs(mean, settings, 0), std::invalid_argument);
  settings = CmaEsSettings{};
  settings.initial_sigma = 0.0;
  EXPECT_THROW(CmaEs(mean, settings, 0), std::invalid_argument);
  settings.initial_sigma = std::numeric_limits<double>::infinity();
  EXPECT_THROW(CmaEs(mean, settings, 0), std::invalid_argument);
  EXPECT_THROW(CmaEs(Eigen::VectorXd(0), CmaEsSettings{}, 0), std::invalid_argument);
  Eigen::VectorXd nan_mean = mean;
  nan_mean(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CmaEs(nan_mean, CmaEsSettings{}, 0), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// Cross-entropy method

TEST(CrossEntropyMethod, FirstGenerationSamplesTheInitialGaussian) {
  CemSettings settings;
  settings.population = 20000;
  settings.initial_std = 2.0;
  const Eigen::Vector2d mean(1.0, -3.0);
  CrossEntropyMethod cem(mean, settings, 2);
  EXPECT_EQ(cem.eliteCount(), 4000);
  const Eigen::MatrixXd& x = cem.ask();
  ASSERT_EQ(x.rows(), 2);
  ASSERT_EQ(x.cols(), 20000);
  const Eigen::VectorXd sample_mean = x.rowwise().mean();
  const Eigen::VectorXd sample_std =
      ((x.colwise() - sample_mean).array().square().rowwise().mean()).sqrt();
  // Standard errors: 2 / sqrt(20000) = 0.014 for the mean, ~0.5% of 2 for the std.
  EXPECT_LT((sample_mean - mean).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_LT((sample_std.array() - 2.0).abs().maxCoeff(), 0.04);
}

TEST(CrossEntropyMethod, EliteRefitMatchesAHandComputation) {
  CemSettings settings;
  settings.population = 5;
  settings.elite_fraction = 0.4;  // K = 2
  CrossEntropyMethod cem(Eigen::Vector2d(0.5, -1.0), settings, 7);
  ASSERT_EQ(cem.eliteCount(), 2);
  const Eigen::MatrixXd x = cem.ask();
  // Columns 3 and 1 score best: m = (x3 + x1) / 2, s = |x3 - x1| / 2 per coordinate.
  cem.tell(Eigen::Matrix<double, 5, 1>(0.0, 4.0, -2.0, 9.0, 1.0));
  EXPECT_EQ(cem.generation(), 1);
  EXPECT_LT((cem.mean() - 0.5 * (x.col(3) + x.col(1))).norm(), 1e-15);
  EXPECT_LT((cem.stddev() - 0.5 * (x.col(3) - x.col(1)).cwiseAbs()).norm(), 1e-15);

  // All scores tied: the elite is the first K columns (ties go to the lower index).
  const Eigen::MatrixXd x2 = cem.ask();
  cem.tell(Eigen::VectorXd::Constant(5, 1.0));
  EXPECT_LT((cem.mean() - 0.5 * (x2.col(0) + x2.col(1))).norm(), 1e-15);
  EXPECT_LT((cem.stddev() - 0.5 * (x2.col(0) - x2.col(1)).cwiseAbs()).norm(), 1e-15);
}

TEST(CrossEntropyMethod, NoisyScheduleAddsALinearlyDecreasingVariance) {
  CemSettings settings;
  settings.population = 100000;
  settings.elite_fraction = 1.0;  // the refit s^2 is then the sample variance, which shows e_t
  settings.initial_std = 0.2;
  settings.extra_std = 0.5;
  settings.extra_std_generations = 4;
  CrossEntropyMethod cem(Eigen::VectorXd::Zero(1), settings, 3);
  // e_t = 0.25 max(0, 1 - t / 4). A linearly decreasing added STD would give 0.1406 at t = 1.
  const double expected_extra[] = {0.25, 0.1875, 0.125, 0.0625, 0.0, 0.0};
  for (int t = 0; t < 6; ++t) {
    ASSERT_EQ(cem.generation(), t);
    EXPECT_DOUBLE_EQ(cem.extraVariance(), expected_extra[t]) << "generation " << t;
    const double refit_variance = cem.stddev()(0) * cem.stddev()(0);
    const Eigen::MatrixXd& x = cem.ask();
    const double sample_variance = (x.array() - x.mean()).square().mean();
    // Standard error of the sample variance: sqrt(2 / N) var <= 0.003 here.
    EXPECT_NEAR(sample_variance - refit_variance, expected_extra[t], 0.01) << "generation " << t;
    cem.tell(x.row(0).transpose());
  }
  // Each generation's noise stays in the full-elite refit: 0.2^2 + 0.25 + ... + 0.0625.
  EXPECT_NEAR(cem.stddev()(0) * cem.stddev()(0), 0.04 + 0.625, 0.01);
}

TEST(CrossEntropyMethod, NoisyCemConvergesOnASphereWherePlainCemStalls) {
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(10, 3.0);
  CemSettings plain;  // population 100, elite 0.2, initial std 1
  CemSettings noisy = plain;
  noisy.extra_std = 1.0;
  noisy.extra_std_generations = 50;
  CrossEntropyMethod plain_cem(start, plain, 0);
  CrossEntropyMethod noisy_cem(start, noisy, 0);
  // Budget: 200 generations of 100 candidates.
  EXPECT_LT(minimise(&noisy_cem, sphere, 1e-12, 200), 200);
  EXPECT_LT(noisy_cem.mean().norm(), 1e-6);
  // Plain CEM's variance collapses before the mean arrives (the premature convergence
  // that the extra noise prevents).
  minimise(&plain_cem, sphere, 1e-12, 200);
  EXPECT_GT(plain_cem.mean().norm(), 0.1);
  EXPECT_LT(plain_cem.stddev().maxCoeff(), 1e-6);
}

TEST(CrossEntropyMethod, AskAndTellAllocateNothing) {
  CrossEntropyMethod cem(Eigen::VectorXd::Ones(50), CemSettings{}, 2);
  Eigen::VectorXd scores(cem.population());
  for (int g = 0; g < 3; ++g) {
    testing::AllocationCounter counter;
    scores = -cem.ask().colwise().squaredNorm().transpose();
    cem.tell(scores);
    EXPECT_EQ(counter.count(), 0) << "generation " << g;
  }
}

TEST(CrossEntropyMethod, IsDeterministicGivenTheSeed) {
  CemSettings settings;
  settings.population = 30;
  settings.extra_std = 0.3;
  settings.extra_std_generations = 5;
  CrossEntropyMethod a(Eigen::VectorXd::Ones(4), settings, 21);
  CrossEntropyMethod b(Eigen::VectorXd::Ones(4), settings, 21);
  CrossEntropyMethod other(Eigen::VectorXd::Ones(4), settings, 22);
  minimise(&a, sphere, 0.0, 10);
  minimise(&b, sphere, 0.0, 10);
  minimise(&other, sphere, 0.0, 10);
  EXPECT_EQ(a.mean(), b.mean());
  EXPECT_EQ(a.stddev(), b.stddev());
  EXPECT_EQ(a.ask(), b.ask());
  EXPECT_NE(a.mean(), other.mean());
}

TEST(CrossEntropyMethod, AskTellContract) {
  CemSettings settings;
  settings.population = 8;
  CrossEntropyMethod cem(Eigen::VectorXd::Zero(3), settings, 4);
  CrossEntropyMethod twin(Eigen::VectorXd::Zero(3), settings, 4);
  EXPECT_THROW(cem.tell(Eigen::VectorXd::Zero(8)), std::invalid_argument);  // before ask
  const Eigen::MatrixXd first = cem.ask();
  ASSERT_EQ(first.rows(), 3);
  ASSERT_EQ(first.cols(), 8);
  EXPECT_EQ(cem.ask(), first);
  EXPECT_THROW(cem.tell(Eigen::VectorXd::Zero(7)), std::invalid_argument);
  Eigen::VectorXd bad = Eigen::VectorXd::Zero(8);
  bad(5) = -std::numeric_limits<double>::infinity();
  try {
    cem.tell(bad);
    FAIL() << "non-finite score accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("score 5"), std::string::npos) << e.what();
  }
  EXPECT_EQ(cem.generation(), 0);
  EXPECT_EQ(cem.mean(), Eigen::VectorXd::Zero(3));
  EXPECT_EQ(cem.ask(), first);
  twin.ask();
  const Eigen::VectorXd scores = first.row(0).transpose();
  cem.tell(scores);
  twin.tell(scores);
  EXPECT_EQ(cem.mean(), twin.mean());
  EXPECT_EQ(cem.stddev(), twin.stddev());
  EXPECT_NE(cem.ask(), first);
}

TEST(CrossEntropyMethod, RejectsBadSettings) {
  const Eigen::VectorXd mean = Eigen::VectorXd::Zero(2);
  const auto make = [&mean](const CemSettings& s) { CrossEntropyMethod cem(mean, s, 0); };
  CemSettings s;
  s.population = 0;
  EXPECT_THROW(make(s), std::invalid_argument);
  s = CemSettings{};
  s.elite_fraction = 0.0;
  EXPECT_THROW(make(s), std::invalid_argument);
  s.elite_fraction = 1.5;
  EXPECT_THROW(make(s), std::invalid_argument);
  s = CemSettings{};
  s.initial_std = -1.0;
  EXPECT_THROW(make(s), std::invalid_argument);
  s = CemSettings{};
  s.extra_std = -0.1;
  EXPECT_THROW(make(s), std::invalid_argument);
  s = CemSettings{};
  s.extra_std = 0.5;  // noise over zero generations would never be applied
  EXPECT_THROW(make(s), std::invalid_argument);
  s.extra_std_generations = -1;
  EXPECT_THROW(make(s), std::invalid_argument);
  EXPECT_THROW(CrossEntropyMethod(Eigen::VectorXd(0), CemSettings{}, 0), std::invalid_argument);
  EXPECT_NO_THROW(make(CemSettings{}));
  s = CemSettings{};
  s.population = 3;
  s.elite_fraction = 0.01;  // rounds to 0 elites: at least one is kept
  EXPECT_EQ(CrossEntropyMethod(mean, s, 0).eliteCount(), 1);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
