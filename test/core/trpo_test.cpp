#include "trpo_ros/core/trpo.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "numerical_checks.h"
#include "trpo_ros/core/conjugate_gradient.h"

namespace trpo_ros {
namespace {

using testing::finiteDifferenceGradient;
using testing::randomMatrix;
using testing::randomVector;
using testing::relativeError;

PolicyArchitecture gaussianArchitecture() {
  PolicyArchitecture a;
  a.distribution = "gaussian";
  a.observation_size = 3;
  a.action_size = 2;
  a.hidden_sizes = {8};
  return a;
}

/// Samples from pi_theta at random states; the advantage rewards actions near a
/// state-dependent target, so a better policy exists.
TrpoBatch syntheticBatch(const StochasticPolicy& policy, const Eigen::VectorXd& theta, int states,
                         std::uint64_t seed, SurrogateKind kind = SurrogateKind::kSinglePath,
                         int k = 1) {
  TrpoBatch batch;
  batch.surrogate = kind;
  batch.actions_per_state = k;
  batch.observations = randomMatrix(policy.observationSize(), states, seed, 1.5);
  policy.distributions(theta, batch.observations, &batch.old_distributions);
  batch.actions.resize(policy.actionSize(), states * k);
  batch.advantages.resize(states * k);
  std::mt19937_64 engine(seed + 1);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Eigen::VectorXd noise(policy.noiseSize());
  for (int j = 0; j < states * k; ++j) {
    const int s = j / k;
    if (kind == SurrogateKind::kVineAllActions) {
      batch.actions(0, j) = j % k;
    } else {
      for (int i = 0; i < noise.size(); ++i) {
        noise(i) = policy.isDiscrete() ? uniform(engine) : normal(engine);
      }
      policy.distribution().sample(batch.old_distributions.col(s), noise, batch.actions.col(j));
    }
    const double target = std::sin(batch.observations(0, s)) + 0.5 * batch.observations(1, s);
    batch.advantages(j) =
        policy.isDiscrete()
            ? (static_cast<int>(batch.actions(0, j)) == (target > 0 ? 2 : 0) ? 1.0 : -0.5)
            : -(batch.actions.col(j).array() - target).square().sum();
  }
  if (kind == SurrogateKind::kSinglePath) {
    batch.advantages.array() -= batch.advantages.mean();
    batch.advantages /= std::sqrt(batch.advantages.squaredNorm() / batch.advantages.size());
  }
  return batch;
}

double meanKl(const StochasticPolicy& policy, const TrpoBatch& batch, const Eigen::VectorXd& theta,
              double* max_kl = nullptr) {
  Eigen::MatrixXd params;
  policy.distributions(theta, batch.observations, &params);
  Eigen::VectorXd kl;
  policy.distribution().kl(batch.old_distributions, params, &kl);
  if (max_kl != nullptr) *max_kl = kl.maxCoeff();
  return kl.mean();
}

double surrogateAt(const StochasticPolicy& policy, const TrpoBatch& batch,
                   const Eigen::VectorXd& theta) {
  Eigen::VectorXd g;
  return surrogateGradient(policy, batch, theta, &g);
}

/// s = CG(A, g) with the settings' Fisher, in the settings' precision: the direction
/// every rule starts from. shs: s^T A s by one more product.
template <typename Fvp>
Eigen::VectorXd solveDirection(const StochasticPolicy& policy, const TrpoBatch& batch,
                               const Eigen::VectorXd& theta, const TrpoSettings& settings,
                               FisherKind kind, double* shs) {
  Eigen::VectorXd g;
  surrogateGradient(policy, batch, theta, &g);
  FisherSettings fs;
  fs.kind = kind;
  fs.subsample = settings.fvp_subsample;
  fs.damping = settings.damping;
  fs.seed = settings.fvp_seed;
  Fvp fvp(policy, theta, batch, fs);
  ConjugateGradientSettings cs;
  cs.max_iterations = settings.cg_iterations;
  cs.residual_tolerance = settings.cg_residual_tol;
  ConjugateGradientResult cg;
  conjugateGradient(fvp.asOperator(), g, cs, &cg);
  if (shs != nullptr) {
    Eigen::VectorXd as;
    fvp.apply(cg.x, &as);
    *shs = cg.x.dot(as);
  }
  return cg.x;
}

Eigen::VectorXd searchDirection(const StochasticPolicy& policy, const TrpoBatch& batch,
                                const Eigen::VectorXd& theta, const TrpoSettings& settings,
                                FisherKind kind, double* shs = nullptr) {
  return settings.fvp_single_precision
             ? solveDirection<FisherVectorProductF>(policy, batch, theta, settings, kind, shs)
             : solveDirection<FisherVectorProduct>(policy, batch, theta, settings, kind, shs);
}

TEST(SurrogateGradient, MatchesFiniteDifferencesInTheta) {
  const StochasticPolicy policy(gaussianArchitecture(), 1);
  const TrpoBatch batch = syntheticBatch(policy, policy.theta(), 30, 2);
  const Eigen::VectorXd theta = policy.theta() + randomVector(policy.numParameters(), 3, 0.2);
  Eigen::VectorXd g;
  surrogateGradient(policy, batch, theta, &g);
  const Eigen::VectorXd fd = finiteDifferenceGradient(
      [&](const Eigen::VectorXd& t) { return surrogateAt(policy, batch, t); }, theta);
  EXPECT_LT(relativeError(g, fd), 1e-7);
}

TEST(TrpoUpdate, ImprovesTheSurrogateWithinTheKlBound) {
  const StochasticPolicy policy(gaussianArchitecture(), 4);
  const TrpoBatch batch = syntheticBatch(policy, policy.theta(), 2000, 5);
  Eigen::VectorXd theta = policy.theta();
  const TrpoSettings settings;
  const TrpoStats stats = trpoUpdate(policy, batch, settings, &theta);
  ASSERT_TRUE(stats.accepted) << stats.message;
  EXPECT_NE(theta, policy.theta());
  EXPECT_GT(stats.surrogate_after, stats.surrogate_before);
  EXPECT_NEAR(stats.surrogate_before, surrogateAt(policy, batch, policy.theta()), 1e-12);
  EXPECT_NEAR(stats.surrogate_after, surrogateAt(policy, batch, theta), 1e-12);
  double max_kl = 0.0;
  const double kl = meanKl(policy, batch, theta, &max_kl);
  EXPECT_NEAR(stats.mean_kl, kl, 1e-15);
  EXPECT_NEAR(stats.max_kl, max_kl, 1e-15);
  EXPECT_LE(kl, settings.max_kl);
  EXPECT_GT(kl, 0.1 * settings.max_kl);  // a real step, not a vanishing one
  EXPECT_GE(stats.cg_iterations, 1);
  EXPECT_LE(stats.cg_iterations, 10);
  EXPECT_EQ(stats.fvp_states, 200);
  EXPECT_GT(stats.expected_improvement, 0.0);
  EXPECT_NEAR(stats.actual_improvement, stats.surrogate_after - stats.surrogate_before, 1e-15);
  Eigen::VectorXd entropy;
  Eigen::MatrixXd params;
  policy.distributions(policy.theta(), batch.observations, &params);
  policy.distribution().entropy(params, &entropy);
  EXPECT_NEAR(stats.entropy, entropy.mean(), 1e-12);
}

TEST(TrpoUpdate, StepIsAFractionOfBetaSWithBetaFromShsAndTheFullStepMeetsDelta) {
  const StochasticPolicy policy(gaussianArchitecture(), 6);
  const TrpoBatch batch = syntheticBatch(policy, policy.theta(), 1000, 7);
  TrpoSettings settings;
  settings.max_kl = 1e-4;
  settings.fvp_subsample = 1.0;
  // Small damping, not tiny: at 1e-6 CG grows s along near-null directions of A, where
  // the KL's higher-order terms dominate and the quadratic model fails.
  settings.damping = 1e-3;
  settings.cg_iterations = 50;
  settings.fvp_single_precision = false;  // exact comparisons below
  Eigen::VectorXd theta = policy.theta();
  const TrpoStats stats = trpoUpdate(policy, batch, settings, &theta);
  ASSERT_TRUE(stats.accepted) << stats.message;
  double shs = 0.0;
  const Eigen::VectorXd s =
      searchDirection(policy, batch, policy.theta(), settings, FisherKind::kAnalytic, &shs);
  EXPECT_NEAR(stats.shs, shs, 1e-8 * shs);
  const double beta = std::sqrt(2 * settings.max_kl / shs);
  EXPECT_NEAR(stats.step_size, beta, 1e-6 * beta);
  // The accepted step is backtrack_ratio^j of the full step beta s.
  const double j = std::log(stats.step_fraction) / std::log(settings.backtrack_ratio);
  EXPECT_NEAR(j, std::round(j), 1e-9);
  EXPECT_EQ(stats.line_search_steps, static_cast<int>(std::round(j)) + 1);
  EXPECT_LT(relativeError(theta - policy.theta(), stats.step_fraction * beta * s), 1e-10);
  // Full-batch Fisher, small damping, small delta: the quadratic model of the KL is
  // accurate, so the full step lands on delta.
  EXPECT_NEAR(meanKl(policy, batch, policy.theta() + beta * s), settings.max_kl,
              0.02 * settings.max_kl);
}

TEST(TrpoUpdate, LineSearchNeverAcceptsKlAboveDeltaOrAWorseSurrogate) {
  int accepted = 0, rejected = 0, backtracked = 0;
  const double deltas[] = {1e-3, 0.01, 0.1, 1.0, 5.0};
  for (int trial = 0; trial < 20; ++trial) {
    PolicyArchitecture a = gaussianArchitecture();
    if (trial % 2 == 1) {
      a.distribution = "categorical";
      a.action_size = 3;
    }
    const StochasticPolicy policy(a, 100 + trial);
    const Eigen::VectorXd theta_old =
        policy.theta() + randomVector(policy.numParameters(), 200 + trial, 0.5);
    const TrpoBatch batch = syntheticBatch(policy, theta_old, 300, 300 + trial);
    TrpoSettings settings;
    settings.max_kl = deltas[trial % 5];
    settings.max_backtracks = 1 + trial % 4;
    settings.backtrack_ratio = 0.5;
    settings.fvp_seed = trial;
    Eigen::VectorXd theta = theta_old;
    const TrpoStats stats = trpoUpdate(policy, batch, settings, &theta);
    if (stats.accepted) {
      ++accepted;
      EXPECT_LE(meanKl(policy, batch, theta), settings.max_kl) << "trial " << trial;
      EXPECT_GT(surrogateAt(policy, batch, theta), surrogateAt(policy, batch, theta_old))
          << "trial " << trial;
      if (stats.line_search_steps > 1) ++backtracked;
    } else {
      ++rejected;
      EXPECT_EQ(theta, theta_old) << "trial " << trial;  // bit-identical
      EXPECT_EQ(stats.step_fraction, 0.0);
      EXPECT_EQ(stats.surrogate_after, stats.surrogate_before);
      EXPECT_EQ(stats.line_search_steps, settings.max_backtracks);
    }
  }
  // The trials exercise all three outcomes.
  EXPECT_GT(accepted, 0);
  EXPECT_GT(backtracked, 0);
  EXPECT_GT(rejected, 0);
}

TEST(TrpoUpdate, RejectedStepLeavesThetaBitIdenticalAndSaysWhy) {
  const StochasticPolicy policy(gaussianArchitecture(), 8);
  TrpoBatch batch = syntheticBatch(policy, policy.theta(), 500, 9);
  // A stale batch: pi_old's std is 20% larger than pi_theta's, so KL(old || theta) is
  // already above delta at theta_old, and every small step keeps it there.
  batch.old_distributions.bottomRows(2).array() += std::log(1.2);
  Eigen::VectorXd theta = policy.theta();
  const Eigen::VectorXd before = theta;
  const TrpoStats stats = trpoUpdate(policy, batch, TrpoSettings{}, &theta);
  EXPECT_FALSE(stats.accepted);
  EXPECT_EQ(theta, before);
  EXPECT_EQ(stats.line_search_steps, 10);
  EXPECT_NE(stats.message.find("line search"), std::string::npos) << stats.message;
  EXPECT_EQ(stats.expected_improvement, 0.0);
  EXPECT_NEAR(stats.mean_kl, meanKl(policy, batch, theta), 1e-15);
  EXPECT_GT(stats.mean_kl, 0.01);
}

TEST(TrpoUpdate, GuardsDegenerateStepsAndLeavesThetaUnchanged) {
  const StochasticPolicy policy(gaussianArchitecture(), 10);
  const TrpoBatch batch = syntheticBatch(policy, policy.theta(), 200, 11);
  Eigen::VectorXd theta = policy.theta();

  // The update is invariant to the advantages' scale while the gradient is finite...
  TrpoBatch scaled = batch;
  scaled.advantages *= 1e150;
  EXPECT_TRUE(trpoUpdate(policy, scaled, TrpoSettings{}, &theta).accepted);
  // ...and stops, unchanged, once it is not.
  theta = policy.theta();
  scaled.advantages *= 1e10;
  const TrpoStats overflow = trpoUpdate(policy, scaled, TrpoSettings{}, &theta);
  EXPECT_FALSE(overflow.accepted);
  EXPECT_EQ(theta, policy.theta());
  EXPECT_FALSE(std::isfinite(overflow.gradient_norm));
  EXPECT_EQ(overflow.line_search_steps, 0);

  // s^T A s <= 0 (here s = 0: a residual tolerance met before any CG step): no step.
  TrpoSettings no_cg;
  no_cg.cg_residual_tol = 1e300;
  const TrpoStats degenerate = trpoUpdate(policy, batch, no_cg, &theta);
  EXPECT_FALSE(degenerate.accepted);
  EXPECT_EQ(degenerate.cg_iterations, 0);
  EXPECT_EQ(degenerate.shs, 0.0);
  EXPECT_EQ(degenerate.line_search_steps, 0);
  EXPECT_NE(degenerate.message.find("not positive"), std::string::npos) << degenerate.message;
  EXPECT_EQ(theta, policy.theta());

  TrpoBatch flat = batch;
  flat.advantages.setZero();
  const TrpoStats zero = trpoUpdate(policy, flat, TrpoSettings{}, &theta);
  EXPECT_FALSE(zero.accepted);
  EXPECT_EQ(zero.message, "zero gradient");
  EXPECT_EQ(theta, policy.theta());
}

TEST(TrpoUpdate, FixedStepNaturalGradientIsStepTimesTheCgSolution) {
  const StochasticPolicy policy(gaussianArchitecture(), 12);
  const TrpoBatch batch = syntheticBatch(policy, policy.theta(), 800, 13);
  TrpoSettings settings;
  settings.step_rule = StepRule::kNaturalGradientFixedStep;
  settings.natural_step_size = 0.3;
  settings.fvp_seed = 4;
  Eigen::VectorXd theta = policy.theta();
  const TrpoStats stats = trpoUpdate(policy, batch, settings, &theta);
  ASSERT_TRUE(stats.accepted) << stats.message;
  EXPECT_EQ(stats.line_search_steps, 1);
  const Eigen::VectorXd s =
      searchDirection(policy, batch, policy.theta(), settings, FisherKind::kAnalytic);
  EXPECT_LT(relativeError(theta - policy.theta(), 0.3 * s), 1e-12);
  // It is unconstrained: a large step size goes far past delta and is still taken.
  settings.natural_step_size = 30.0;
  theta = policy.theta();
  const TrpoStats big = trpoUpdate(policy, batch, settings, &theta);
  EXPECT_TRUE(big.accepted);
  EXPECT_GT(big.mean_kl, settings.max_kl);
}

TEST(TrpoUpdate, EmpiricalFisherStepFollowsTheScoreCovariance) {
  const StochasticPolicy policy(gaussianArchitecture(), 14);
  const TrpoBatch batch = syntheticBatch(policy, policy.theta(), 800, 15);
  TrpoSettings settings;
  settings.step_rule = StepRule::kEmpiricalFisher;
  Eigen::VectorXd theta = policy.theta();
  const TrpoStats stats = trpoUpdate(policy, batch, settings, &theta);
  ASSERT_TRUE(stats.accepted) << stats.message;
  double shs = 0.0;
  const Eigen::VectorXd s =
      searchDirection(policy, batch, policy.theta(), settings, FisherKind::kEmpirical, &shs);
  EXPECT_LT(relativeError(theta - policy.theta(), stats.step_fraction * stats.step_size * s),
            1e-10);
  EXPECT_NEAR(stats.step_size, std::sqrt(2 * settings.max_kl / shs), 1e-6 * stats.step_size);
  EXPECT_LE(stats.mean_kl, settings.max_kl);
  // A different matrix: the analytic direction is not parallel to it.
  const Eigen::VectorXd analytic =
      searchDirection(policy, batch, policy.theta(), settings, FisherKind::kAnalytic);
  EXPECT_LT(std::abs(analytic.normalized().dot(s.normalized())), 0.999);
}

TEST(TrpoUpdate, MaxKlRuleBoundsTheWorstStateWhereTheMeanRuleDoesNot) {
  const StochasticPolicy policy(gaussianArchitecture(), 16);
  const TrpoBatch batch = syntheticBatch(policy, policy.theta(), 1000, 17);
  TrpoSettings settings;
  settings.max_backtracks = 25;
  Eigen::VectorXd theta_mean = policy.theta();
  const TrpoStats mean_rule = trpoUpdate(policy, batch, settings, &theta_mean);
  ASSERT_TRUE(mean_rule.accepted);
  EXPECT_GT(mean_rule.max_kl, settings.max_kl);  // the mean bound lets some states move further
  settings.step_rule = StepRule::kMaxKl;
  Eigen::VectorXd theta_max = policy.theta();
  const TrpoStats max_rule = trpoUpdate(policy, batch, settings, &theta_max);
  ASSERT_TRUE(max_rule.accepted) << max_rule.message;
  double max_kl = 0.0;
  meanKl(policy, batch, theta_max, &max_kl);
  EXPECT_LE(max_kl, settings.max_kl);
  EXPECT_GT(max_rule.line_search_steps, mean_rule.line_search_steps);  // it rejected larger steps
  // Same direction and beta; only the accepted fraction differs.
  EXPECT_EQ(max_rule.step_size, mean_rule.step_size);
  EXPECT_LT(relativeError((theta_max - policy.theta()) / max_rule.step_fraction,
                          (theta_mean - policy.theta()) / mean_rule.step_fraction),
            1e-10);
}

TEST(TrpoUpdate, VineBatchesImproveTheirSurrogates) {
  {
    const StochasticPolicy policy(gaussianArchitecture(), 18);
    const TrpoBatch batch =
        syntheticBatch(policy, policy.theta(), 300, 19, SurrogateKind::kVineSelfNormalized, 4);
    Eigen::VectorXd theta = policy.theta();
    const TrpoStats stats = trpoUpdate(policy, batch, TrpoSettings{}, &theta);
    ASSERT_TRUE(stats.accepted) << stats.message;
    EXPECT_GT(stats.surrogate_after, stats.surrogate_before);
    EXPECT_LE(stats.mean_kl, 0.01);
  }
  {
    PolicyArchitecture a = gaussianArchitecture();
    a.distribution = "categorical";
    a.action_size = 3;
    const StochasticPolicy policy(a, 20);
    const TrpoBatch batch =
        syntheticBatch(policy, policy.theta(), 300, 21, SurrogateKind::kVineAllActions, 3);
    Eigen::VectorXd theta = policy.theta();
    const TrpoStats stats = trpoUpdate(policy, batch, TrpoSettings{}, &theta);
    ASSERT_TRUE(stats.accepted) << stats.message;
    EXPECT_GT(stats.surrogate_after, stats.surrogate_before);
    EXPECT_LE(stats.mean_kl, 0.01);
  }
}

TEST(TrpoUpdate, AReusedWorkspaceGivesBitIdenticalResults) {
  const StochasticPolicy policy(gaussianArchitecture(), 24);
  const TrpoBatch batch = syntheticBatch(policy, policy.theta(), 500, 25);
  const TrpoBatch other = syntheticBatch(policy, policy.theta(), 300, 26);
  for (bool single : {true, false}) {
    TrpoSettings settings;
    settings.fvp_single_precision = single;
    Eigen::VectorXd fresh = policy.theta();
    const TrpoStats a = trpoUpdate(policy, batch, settings, &fresh);
    TrpoWorkspace workspace;
    Eigen::VectorXd reused = policy.theta();
    trpoUpdate(policy, other, settings, &reused, &workspace);  // sized for another batch
    reused = policy.theta();
    const TrpoStats b = trpoUpdate(policy, batch, settings, &reused, &workspace);
    ASSERT_TRUE(a.accepted);
    EXPECT_EQ(fresh, reused);
    EXPECT_EQ(a.surrogate_after, b.surrogate_after);
    EXPECT_EQ(a.mean_kl, b.mean_kl);
    Eigen::VectorXd g1, g2;
    EXPECT_EQ(surrogateGradient(policy, batch, policy.theta(), &g1),
              surrogateGradient(policy, batch, policy.theta(), &g2, &workspace));
    EXPECT_EQ(g1, g2);
  }
}

// The Trainer's pi_old pass, handed on through the workspace, gives the update that a
// second forward pass would; the flag is spent by the call.
TEST(TrpoUpdate, TheCallersForwardPassAtThetaOldGivesTheSameUpdate) {
  const StochasticPolicy policy(gaussianArchitecture(), 27);
  TrpoBatch batch = syntheticBatch(policy, policy.theta(), 400, 28);
  for (bool single : {true, false}) {
    TrpoSettings settings;
    settings.fvp_single_precision = single;
    Eigen::VectorXd repeated = policy.theta();
    const TrpoStats a = trpoUpdate(policy, batch, settings, &repeated);
    TrpoWorkspace workspace;
    policy.distributions(policy.theta(), batch.observations, &workspace.batch,
                         &batch.old_distributions);
    workspace.batch_holds_theta_old = true;
    Eigen::VectorXd reused = policy.theta();
    const TrpoStats b = trpoUpdate(policy, batch, settings, &reused, &workspace);
    EXPECT_FALSE(workspace.batch_holds_theta_old);
    ASSERT_TRUE(a.accepted);
    EXPECT_EQ(repeated, reused);
    EXPECT_EQ(a.surrogate_before, b.surrogate_before);
    EXPECT_EQ(a.surrogate_after, b.surrogate_after);
    EXPECT_EQ(a.gradient_norm, b.gradient_norm);
    EXPECT_EQ(a.entropy, b.entropy);
    EXPECT_EQ(a.mean_kl, b.mean_kl);
  }
}

// fvp_threads splits the Fisher-vector products over threads in fixed blocks: the update
// is the same to rounding as on one thread, and the same bits on every run.
TEST(TrpoUpdate, FvpThreadsGiveTheOneThreadUpdateToRoundingAndTheSameBitsEveryRun) {
  const StochasticPolicy policy(gaussianArchitecture(), 29);
  const TrpoBatch batch = syntheticBatch(policy, policy.theta(), 600, 30);
  for (bool single : {true, false}) {
    TrpoSettings settings;
    settings.fvp_single_precision = single;
    settings.fvp_subsample = 1.0;
    Eigen::VectorXd one = policy.theta();
    const TrpoStats a = trpoUpdate(policy, batch, settings, &one);
    settings.fvp_threads = 2;
    Eigen::VectorXd two = policy.theta();
    const TrpoStats b = trpoUpdate(policy, batch, settings, &two);
    ASSERT_TRUE(a.accepted);
    ASSERT_TRUE(b.accepted);
    EXPECT_EQ(a.fvp_states, b.fvp_states);
    const double step = (one - policy.theta()).norm();
    EXPECT_LT((two - one).norm(), (single ? 1e-4 : 1e-9) * step);
    EXPECT_NEAR(b.mean_kl, a.mean_kl, (single ? 1e-4 : 1e-9) * a.mean_kl);
    TrpoWorkspace workspace;
    for (int repeat = 0; repeat < 5; ++repeat) {
      Eigen::VectorXd again = policy.theta();
      trpoUpdate(policy, batch, settings, &again, &workspace);
      ASSERT_EQ(again, two);
    }
  }
}

TEST(TrpoUpdate, RejectsInputsThatDoNotFit) {
  const StochasticPolicy policy(gaussianArchitecture(), 22);
  const TrpoBatch batch = syntheticBatch(policy, policy.theta(), 50, 23);
  Eigen::VectorXd short_theta = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(trpoUpdate(policy, batch, TrpoSettings{}, &short_theta), std::invalid_argument);
  Eigen::VectorXd theta = policy.theta();
  TrpoSettings bad;
  bad.backtrack_ratio = 1.0;
  EXPECT_THROW(trpoUpdate(policy, batch, bad, &theta), std::invalid_argument);
  bad = TrpoSettings{};
  bad.fvp_threads = 0;
  EXPECT_THROW(trpoUpdate(policy, batch, bad, &theta), std::invalid_argument);
  TrpoBatch wrong = batch;
  wrong.observations = Eigen::MatrixXd::Zero(4, 50);
  EXPECT_THROW(trpoUpdate(policy, wrong, TrpoSettings{}, &theta), std::invalid_argument);
  EXPECT_EQ(theta, policy.theta());
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
