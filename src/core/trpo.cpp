#include "trpo_ros/core/trpo.h"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "trpo_ros/core/block_threads.h"
#include "trpo_ros/core/column_blocks.h"
#include "trpo_ros/core/conjugate_gradient.h"
#include "trpo_ros/core/setting_problem.h"

namespace trpo_ros {

namespace {

void checkTheta(const StochasticPolicy& policy, const Eigen::Ref<const Eigen::VectorXd>& theta,
                const TrpoBatch& batch) {
  if (theta.size() != policy.numParameters()) {
    throw std::invalid_argument("trpoUpdate: theta has " + std::to_string(theta.size()) +
                                " entries, the policy has " +
                                std::to_string(policy.numParameters()) + " parameters");
  }
  if (!theta.allFinite()) throw std::invalid_argument("trpoUpdate: theta has a non-finite entry");
  if (batch.observations.rows() != policy.observationSize()) {
    throw std::invalid_argument(
        "trpoUpdate: observations have " + std::to_string(batch.observations.rows()) +
        " rows, the policy takes " + std::to_string(policy.observationSize()));
  }
  if (!batch.observations.allFinite()) {
    throw std::invalid_argument("trpoUpdate: the batch has a non-finite observation");
  }
}

void checkSettings(const TrpoSettings& s) {
  const std::string problem = trpoSettingsProblem(s);
  if (!problem.empty()) throw std::invalid_argument("trpoUpdate: settings: " + problem);
}

struct KlSummary {
  double mean = 0.0;
  double max = 0.0;
};

KlSummary klSummary(const Distribution& distribution, const Eigen::MatrixXd& old_params,
                    const Eigen::MatrixXd& params) {
  Eigen::VectorXd kl;
  distribution.kl(old_params, params, &kl);
  return KlSummary{kl.mean(), kl.maxCoeff()};
}

/// s ~= A^-1 g by CG on the Fisher-vector product in the given precision.
template <typename Scalar>
void searchDirection(const StochasticPolicy& policy, const Eigen::VectorXd& theta_old,
                     const TrpoBatch& batch, const FisherSettings& fisher,
                     const ConjugateGradientSettings& cg_settings, const Eigen::VectorXd& g,
                     BasicPolicyWorkspace<Scalar>* workspace,
                     std::vector<BasicPolicyWorkspace<Scalar>>* block_workspaces,
                     BlockThreads* threads, ConjugateGradientResult* cg, int* fvp_states) {
  BasicFisherVectorProduct<Scalar> fvp(policy, theta_old, batch, fisher, workspace, threads,
                                       block_workspaces);
  *fvp_states = static_cast<int>(fvp.states().size());
  conjugateGradient(fvp.asOperator(), g, cg_settings, cg);
}

/// policy.distributions(theta, observations) into *params, with the columns split into
/// `blocks` on `threads` (at least as many blocks): each column bit for bit as in one
/// pass. One block: one pass in w->batch, as without threads.
void blockDistributions(const StochasticPolicy& policy, const Eigen::VectorXd& theta,
                        const Eigen::MatrixXd& observations,
                        const std::vector<std::pair<Eigen::Index, Eigen::Index>>& blocks,
                        BlockThreads* threads, TrpoWorkspace* w, Eigen::MatrixXd* params) {
  if (blocks.size() == 1) {
    policy.distributions(theta, observations, &w->batch, params);
    return;
  }
  if (w->block_forward.size() != blocks.size()) w->block_forward.resize(blocks.size());
  if (params->rows() != policy.distributionSize() || params->cols() != observations.cols()) {
    params->resize(policy.distributionSize(), observations.cols());
  }
  threads->run([&](int b) {
    if (b >= static_cast<int>(blocks.size())) return;  // fewer columns than threads
    const Eigen::Index begin = blocks[b].first, columns = blocks[b].second - blocks[b].first;
    TrpoWorkspace::BlockForward& own = w->block_forward[b];
    policy.distributions(theta, observations.middleCols(begin, columns), &own.forward,
                         &own.params);
    params->middleCols(begin, columns) = own.params;
  });
}

}  // namespace

std::string trpoSettingsProblem(const TrpoSettings& s) {
  const auto got = settingProblem;
  if (!(s.max_kl > 0.0) || !std::isfinite(s.max_kl)) return got("max_kl must be > 0", s.max_kl);
  if (s.cg_iterations < 1) return got("cg_iterations must be >= 1", s.cg_iterations);
  if (!(s.cg_residual_tol >= 0.0)) return got("cg_residual_tol must be >= 0", s.cg_residual_tol);
  if (!(s.damping >= 0.0) || !std::isfinite(s.damping)) return got("damping must be >= 0", s.damping);
  if (!(s.fvp_subsample > 0.0 && s.fvp_subsample <= 1.0)) {
    return got("fvp_subsample must be in (0, 1]", s.fvp_subsample);
  }
  if (s.fvp_threads < 1 || s.fvp_threads > kMaxFvpThreads) {
    return got("fvp_threads must be in [1, " + std::to_string(kMaxFvpThreads) + "]",
               s.fvp_threads);
  }
  if (!(s.backtrack_ratio > 0.0 && s.backtrack_ratio < 1.0)) {
    return got("backtrack_ratio must be in (0, 1)", s.backtrack_ratio);
  }
  if (s.max_backtracks < 1) return got("max_backtracks must be >= 1", s.max_backtracks);
  if (!std::isfinite(s.natural_step_size)) {
    return got("natural_step_size must be finite", s.natural_step_size);
  }
  return "";
}

double surrogateGradient(const StochasticPolicy& policy, const TrpoBatch& batch,
                         const Eigen::Ref<const Eigen::VectorXd>& theta, Eigen::VectorXd* gradient,
                         TrpoWorkspace* workspace) {
  checkTheta(policy, theta, batch);
  TrpoWorkspace local;
  TrpoWorkspace& w = workspace != nullptr ? *workspace : local;
  const Surrogate surrogate(policy.distribution(), batch);
  policy.distributions(theta, batch.observations, &w.batch, &w.params);
  const double value = surrogate.valueAndGradient(w.params, &w.params_gradient);
  policy.distributionVjp(theta, w.params_gradient, &w.batch, gradient);
  return value;
}

TrpoStats trpoUpdate(const StochasticPolicy& policy, const TrpoBatch& batch,
                     const TrpoSettings& settings, Eigen::VectorXd* theta,
                     TrpoWorkspace* workspace) {
  checkTheta(policy, *theta, batch);
  checkSettings(settings);
  TrpoWorkspace local;
  TrpoWorkspace& w = workspace != nullptr ? *workspace : local;
  const bool forward_done = w.batch_holds_theta_old;
  w.batch_holds_theta_old = false;  // the line search below overwrites w.batch
  const Distribution& distribution = policy.distribution();
  const Surrogate surrogate(distribution, batch);
  const Eigen::VectorXd theta_old = *theta;
  TrpoStats stats;

  // Gradient at theta_old over the whole batch.
  Eigen::MatrixXd& params = w.params;
  Eigen::VectorXd g;
  if (forward_done) {
    params = batch.old_distributions;
  } else {
    policy.distributions(theta_old, batch.observations, &w.batch, &params);
  }
  stats.surrogate_before = surrogate.valueAndGradient(params, &w.params_gradient);
  stats.surrogate_after = stats.surrogate_before;
  policy.distributionVjp(theta_old, w.params_gradient, &w.batch, &g);
  Eigen::VectorXd entropy;
  distribution.entropy(params, &entropy);
  stats.entropy = entropy.mean();
  const KlSummary kl_old = klSummary(distribution, batch.old_distributions, params);
  stats.mean_kl = kl_old.mean;
  stats.max_kl = kl_old.max;
  stats.gradient_norm = g.norm();
  if (!std::isfinite(stats.gradient_norm) || !std::isfinite(stats.surrogate_before)) {
    stats.message = "non-finite surrogate or gradient at theta_old";
    return stats;
  }
  if (stats.gradient_norm == 0.0) {
    stats.message = "zero gradient";
    return stats;
  }

  // Search direction s ~= A^-1 g.
  FisherSettings fisher;
  fisher.kind = settings.step_rule == StepRule::kEmpiricalFisher ? FisherKind::kEmpirical
                                                                 : FisherKind::kAnalytic;
  fisher.subsample = settings.fvp_subsample;
  fisher.damping = settings.damping;
  fisher.seed = settings.fvp_seed;
  fisher.blocks = settings.fvp_threads;
  ConjugateGradientSettings cg_settings;
  cg_settings.max_iterations = settings.cg_iterations;
  cg_settings.residual_tolerance = settings.cg_residual_tol;
  ConjugateGradientResult cg;
  if (settings.fvp_single_precision) {
    searchDirection<float>(policy, theta_old, batch, fisher, cg_settings, g, &w.fvp_single,
                           &w.fvp_single_blocks, w.threadsFor(settings.fvp_threads), &cg,
                           &stats.fvp_states);
  } else {
    searchDirection<double>(policy, theta_old, batch, fisher, cg_settings, g, &w.fvp,
                            &w.fvp_blocks, w.threadsFor(settings.fvp_threads), &cg,
                            &stats.fvp_states);
  }
  stats.cg_iterations = cg.iterations;
  stats.cg_residual = cg.residual_norm;
  stats.shs = cg.x_dot_ax;
  const Eigen::VectorXd& s = cg.x;
  if (!s.allFinite()) {
    stats.message = "non-finite search direction";
    return stats;
  }

  int max_tries = settings.max_backtracks;
  if (settings.step_rule == StepRule::kNaturalGradientFixedStep) {
    stats.step_size = settings.natural_step_size;
    max_tries = 1;
  } else {
    if (!(stats.shs > 0.0) || !std::isfinite(stats.shs)) {
      stats.message = "s^T A s = " + std::to_string(stats.shs) + " is not positive: no step";
      return stats;
    }
    stats.step_size = std::sqrt(2.0 * settings.max_kl / stats.shs);
  }
  const Eigen::VectorXd full_step = stats.step_size * s;
  const double expected_full = g.dot(full_step);
  const bool bound_max = settings.step_rule == StepRule::kMaxKl;

  // Backtracking line search (for the fixed-step natural gradient: the one step, unchecked).
  const auto blocks =
      columnBlocks(batch.observations.cols(), settings.fvp_threads, kMinBatchColumnsPerThread);
  BlockThreads* threads = blocks.size() > 1 ? w.threadsFor(settings.fvp_threads) : nullptr;
  Eigen::VectorXd candidate(theta_old.size());
  double fraction = 1.0;
  for (int j = 0; j < max_tries; ++j, fraction *= settings.backtrack_ratio) {
    candidate = theta_old + fraction * full_step;
    ++stats.line_search_steps;
    blockDistributions(policy, candidate, batch.observations, blocks, threads, &w, &params);
    const double value = surrogate.value(params);
    const KlSummary kl = klSummary(distribution, batch.old_distributions, params);
    const bool finite = std::isfinite(value) && std::isfinite(kl.max);
    bool ok = finite;
    if (settings.step_rule != StepRule::kNaturalGradientFixedStep) {
      ok =
          ok && (bound_max ? kl.max : kl.mean) <= settings.max_kl && value > stats.surrogate_before;
    }
    if (ok) {
      *theta = candidate;
      stats.accepted = true;
      stats.message = "accepted";
      stats.surrogate_after = value;
      stats.actual_improvement = value - stats.surrogate_before;
      stats.expected_improvement = fraction * expected_full;
      stats.mean_kl = kl.mean;
      stats.max_kl = kl.max;
      stats.step_fraction = fraction;
      return stats;
    }
  }
  stats.message = settings.step_rule == StepRule::kNaturalGradientFixedStep
                      ? "non-finite natural gradient step"
                      : "line search failed: no step fraction met the KL bound with an improvement";
  return stats;
}

}  // namespace trpo_ros
