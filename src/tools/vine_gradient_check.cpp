/// @file vine_gradient_check.cpp
/// `vine_gradient_check`: the vine's surrogate gradient and TRPO step against single
/// path's, at one frozen policy, over many independent batches (issue 13's vine
/// investigation). ROS-free, in-process, with the project's samplers and TRPO update.
///
///   vine_gradient_check --task swimmer_paper [--seed N] [--batches M]
///       [--warmup-iterations W] [--warmup-steps S] [--param KEY=VALUE ...]
///
/// The policy: the task's initial policy for the seed, then W single-path TRPO iterations
/// of S steps (the Trainer of trpo_experiment, with its observation normaliser and value
/// function); then frozen. The settings are the keys of trpo_experiment (--param, e.g.
/// the lines of config/paper/swimmer_exact_vine.yaml). At the frozen policy it draws M
/// single-path batches (batch_steps) and M vine batches (vine/...), each from a reset
/// (no episode carried between batches, so batches are independent), and per batch:
///  - g, the surrogate gradient at theta_old (single path: eq. 14 with advantages
///    A = discounted return to go (lambda 1, section 5.1) minus the warm-up value
///    function, standardised; vine: eq. 16 on the branch Q-values);
///  - the TRPO step (trpoUpdate, delta = trpo/max_kl) and, on the states of that
///    iteration's single-path batch (where the policy acts, for every scheme), its mean
///    KL and the part of it from the mean, the RMS change of the mean action (control
///    units) and the change of the log-std; the vine's step also with the
///    Fisher-vector product on all of its states (trpo/fvp_subsample 1).
/// From the M gradients of each scheme: |E g|^2 and tr Cov g, estimated without bias
/// (pairs of independent batches), the signal-to-noise ratio |E g|^2 / tr Cov g of ONE
/// batch and per simulator step, and cos(E g_vine, E g_single_path) from the cross pairs
/// (the vine's expected gradient is (K-1)/K times the true one's along the same
/// direction at theta_old, so only directions are compared). The same split into the
/// network's parameters (the mean action) and the log-std. Finally the rollout-set
/// states against all trunk states (mean of each observation coordinate, in trunk std).
/// Prints a table; the last line is `VINECHECK key=value ...`.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "command_line.h"
#include "tool_main.h"
#include "trpo_ros/core/estimators.h"
#include "trpo_ros/core/surrogate.h"
#include "trpo_ros/core/trainer.h"
#include "trpo_ros/core/trpo.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/experiment.h"
#include "trpo_ros/sim/samplers.h"

namespace {

using namespace trpo_ros;

constexpr char kUsage[] =
    "usage: vine_gradient_check --task TASK [--seed N] [--batches M] [--warmup-iterations W]\n"
    "         [--warmup-steps S] [--param KEY=VALUE ...]\n";

using trpo_ros::tools::BadArguments;

/// What one batch gives: its gradient, cost and step.
struct BatchResult {
  Eigen::VectorXd gradient;
  double simulator_steps = 0.0;
  double step_kl = 0.0;          ///< mean KL(old || new) of the accepted step (0 if rejected)
  double step_kl_mean_part = 0.0;  ///< the part of it from the mean: sum (dmu)^2 / (2 sigma_new^2)
  double mean_action_rms = 0.0;  ///< RMS over states and action coordinates of dmu
  double log_std_change = 0.0;   ///< mean over action coordinates of d log sigma
  bool accepted = false;
  double line_search_steps = 0.0;  ///< candidates the line search tried (1: the full step)
};

/// Moments of M independent vectors: |E g|^2 and tr Cov g without bias.
struct Moments {
  double signal = 0.0;  ///< |E g|^2
  double noise = 0.0;   ///< tr Cov g
};

Moments moments(const std::vector<Eigen::VectorXd>& g) {
  const double m = static_cast<double>(g.size());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(g[0].size());
  double squares = 0.0;
  for (const Eigen::VectorXd& x : g) {
    sum += x;
    squares += x.squaredNorm();
  }
  Moments out;
  out.signal = (sum.squaredNorm() - squares) / (m * (m - 1.0));
  out.noise = (squares - sum.squaredNorm() / m) / (m - 1.0);
  return out;
}

/// E a . E b from independent samples of a and b (all cross pairs).
double crossSignal(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  Eigen::VectorXd sa = Eigen::VectorXd::Zero(a[0].size()), sb = sa;
  for (const auto& x : a) sa += x;
  for (const auto& x : b) sb += x;
  return sa.dot(sb) / (static_cast<double>(a.size()) * static_cast<double>(b.size()));
}

std::vector<Eigen::VectorXd> block(const std::vector<Eigen::VectorXd>& g, int first, int size) {
  std::vector<Eigen::VectorXd> out;
  for (const auto& x : g) out.push_back(x.segment(first, size));
  return out;
}

/// The step of trpoUpdate on `batch` and its split (Gaussian policies), measured on the
/// normalised observations `states` (the same states for every scheme, so that a step
/// constrained on few states is seen where the policy is used).
void stepStatistics(const StochasticPolicy& policy, const TrpoBatch& batch,
                    const TrpoSettings& settings, const Eigen::MatrixXd& states,
                    BatchResult* out) {
  Eigen::VectorXd theta = policy.theta();
  const TrpoStats stats = trpoUpdate(policy, batch, settings, &theta);
  out->accepted = stats.accepted;
  out->line_search_steps = stats.line_search_steps;
  if (!stats.accepted) return;
  Eigen::MatrixXd before, after;
  policy.distributions(policy.theta(), states, &before);
  policy.distributions(theta, states, &after);
  const int d = policy.actionSize();
  const Eigen::ArrayXXd dmu = after.topRows(d).array() - before.topRows(d).array();
  const Eigen::ArrayXXd sigma_new = after.bottomRows(d).array().exp();
  Eigen::VectorXd kl;
  policy.distribution().kl(before, after, &kl);
  out->step_kl = kl.mean();
  out->step_kl_mean_part =
      (dmu.square() / (2.0 * sigma_new.square())).colwise().sum().mean();
  out->mean_action_rms = std::sqrt(dmu.square().mean());
  out->log_std_change = (after.bottomRows(d).array() - before.bottomRows(d).array()).mean();
}

struct Options {
  ExperimentSettings settings;
  int batches = 8;
  int warmup_iterations = 0;
  int warmup_steps = 10000;
};

Options parse(int argc, char** argv) {
  namespace po = trpo_ros::tools::po;
  Options o;
  long long seed = 0;
  std::vector<std::string> params;
  po::options_description options("options");
  options.add_options()
      ("task", po::value(&o.settings.task)->required(), "a built-in Gaussian task")
      ("seed", po::value(&seed)->default_value(0), "seed, >= 0")
      ("batches", po::value(&o.batches)->default_value(o.batches), "batches per scheme, >= 2")
      ("warmup-iterations", po::value(&o.warmup_iterations)->default_value(o.warmup_iterations),
       "TRPO iterations before the check, >= 0")
      ("warmup-steps", po::value(&o.warmup_steps)->default_value(o.warmup_steps),
       "environment steps per warm-up iteration, >= 1")
      ("param", po::value(&params)->composing(), "KEY=VALUE, a learner parameter (repeatable)");
  trpo_ros::tools::parseCommandLine(argc, argv, options, kUsage);
  trpo_ros::tools::requireAtLeast("--seed", seed, 0LL);
  o.settings.seed = static_cast<std::uint64_t>(seed);
  trpo_ros::tools::requireAtLeast("--batches", o.batches, 2);
  trpo_ros::tools::requireAtLeast("--warmup-iterations", o.warmup_iterations, 0);
  trpo_ros::tools::requireAtLeast("--warmup-steps", o.warmup_steps, 1);
  for (const std::string& p : params) {
    const auto equals = p.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw BadArguments("--param needs KEY=VALUE, got '" + p + "'");
    }
    try {
      setExperimentParameter(p.substr(0, equals), p.substr(equals + 1), &o.settings);
    } catch (const std::invalid_argument& error) {
      throw BadArguments(error.what());
    }
  }
  return o;
}

int run(const Options& o) {
  const ExperimentSettings& s = o.settings;
  EnvironmentSettings environment;
  environment.task = s.task;
  environment.seed = s.seed;
  Environment env(environment);
  if (env.isDiscrete()) throw BadArguments("task '" + s.task + "' is discrete; this check is for Gaussian policies");
  PolicyArchitecture architecture = s.policy;
  architecture.distribution = "gaussian";
  architecture.observation_size = env.observationSize();
  architecture.action_size = env.actionSize();
  TrainerSettings trainer_settings = s.trainer;
  trainer_settings.trpo.step_rule = StepRule::kTrpo;
  Trainer trainer(architecture, trainer_settings, s.seed);

  // Warm-up: single-path TRPO, as trpo_experiment's single_path.
  SinglePathSettings warm;
  warm.num_steps = o.warmup_steps;
  warm.seed = s.seed;
  SinglePathSampler warm_sampler(&env, warm);
  for (int i = 0; i < o.warmup_iterations; ++i) {
    std::vector<ExperienceBatch> batches(1);
    StochasticPolicy sampling = trainer.policy();
    batches[0].policy_version = trainer.policyVersion();
    warm_sampler.sample(&sampling, &batches[0].paths);
    const IterationResult r = trainer.update(batches);
    std::printf("warm-up %d: return %.2f, entropy %.3f\n", i + 1, r.mean_return, r.trpo.entropy);
  }
  const StochasticPolicy frozen = trainer.policy();
  const ObservationNormalizer& normalizer = frozen.normalizer();
  const int n_network = frozen.numNetworkParameters();
  const int n_log_std = frozen.numParameters() - n_network;

  TrpoSettings step_settings = s.trainer.trpo;
  step_settings.step_rule = StepRule::kTrpo;

  std::vector<BatchResult> single(o.batches), vine(o.batches), vine_full_fvp(o.batches);
  SinglePathSettings sp;
  sp.num_steps = s.batch_steps;
  sp.seed = s.seed + 1000;
  sp.continue_episodes = false;
  Environment sp_env(environment);
  SinglePathSampler sp_sampler(&sp_env, sp);
  VineSettings v = s.vine;
  v.gamma = s.trainer.gamma;
  v.seed = s.seed + 2000;
  v.continue_episodes = false;
  Environment vine_env(environment);
  VineSampler vine_sampler(&vine_env, v);
  Eigen::VectorXd rollout_mean_gap = Eigen::VectorXd::Zero(frozen.observationSize());

  for (int b = 0; b < o.batches; ++b) {
    // Every step is measured on this batch's single-path states (50k draws from rho).
    Eigen::MatrixXd reference;
    // Single path: lambda-1 advantages (returns to go minus V), standardised.
    {
      PathBatch paths;
      StochasticPolicy policy = frozen;
      sp_sampler.sample(&policy, &paths);
      TrpoBatch batch;
      Eigen::MatrixXd final_normalized;
      Eigen::VectorXd values, final_values, advantages;
      normalizer.normalizeBatch(paths.observations, &batch.observations);
      normalizer.normalizeBatch(paths.final_observations, &final_normalized);
      trainer.valueFunction().predict(batch.observations, &values);
      trainer.valueFunction().predict(final_normalized, &final_values);
      generalizedAdvantages(paths, s.trainer.gamma, 1.0, values, final_values, &advantages);
      standardize(&advantages);
      batch.surrogate = SurrogateKind::kSinglePath;
      batch.actions_per_state = 1;
      batch.old_distributions = paths.distributions;
      batch.actions = paths.actions;
      batch.advantages = advantages;
      surrogateGradient(frozen, batch, frozen.theta(), &single[b].gradient);
      single[b].simulator_steps = static_cast<double>(paths.simulator_steps);
      reference = batch.observations;
      stepStatistics(frozen, batch, step_settings, reference, &single[b]);
    }
    // Vine: eq. 16 on the branch returns.
    {
      ExperienceBatch experience;
      StochasticPolicy policy = frozen;
      vine_sampler.sample(&policy, &experience);
      const VineBatch& vb = experience.vine;
      TrpoBatch batch;
      normalizer.normalizeBatch(vb.observations, &batch.observations);
      batch.surrogate = SurrogateKind::kVineSelfNormalized;
      batch.actions_per_state = vb.actions_per_state;
      batch.old_distributions = vb.distributions;
      batch.actions = vb.actions;
      batch.advantages = vb.q;
      surrogateGradient(frozen, batch, frozen.theta(), &vine[b].gradient);
      vine[b].simulator_steps = static_cast<double>(experience.paths.simulator_steps);
      stepStatistics(frozen, batch, step_settings, reference, &vine[b]);
      TrpoSettings full = step_settings;
      full.fvp_subsample = 1.0;
      vine_full_fvp[b] = vine[b];
      stepStatistics(frozen, batch, full, reference, &vine_full_fvp[b]);
      // Rollout set against the trunks: coordinate means, in trunk standard deviations.
      const Eigen::MatrixXd& trunk = experience.paths.observations;
      const Eigen::VectorXd trunk_mean = trunk.rowwise().mean();
      const Eigen::VectorXd trunk_std =
          ((trunk.colwise() - trunk_mean).array().square().rowwise().mean().sqrt() + 1e-12)
              .matrix();
      const Eigen::VectorXd set_mean = vb.observations.rowwise().mean();
      rollout_mean_gap += ((set_mean - trunk_mean).array() / trunk_std.array()).matrix() /
                          static_cast<double>(o.batches);
    }
    std::printf("batch %d: single path |g| %.4g, step kl %.4f (mean part %.4f), dmu rms %.4f, "
                "dlogstd %+.4f | vine |g| %.4g, step kl %.4f (mean part %.4f), dmu rms %.4f, "
                "dlogstd %+.4f | vine, FVP on every state: kl %.4f (mean part %.4f), dmu rms %.4f, "
                "dlogstd %+.4f\n",
                b, single[b].gradient.norm(), single[b].step_kl, single[b].step_kl_mean_part,
                single[b].mean_action_rms, single[b].log_std_change, vine[b].gradient.norm(),
                vine[b].step_kl, vine[b].step_kl_mean_part, vine[b].mean_action_rms,
                vine[b].log_std_change, vine_full_fvp[b].step_kl, vine_full_fvp[b].step_kl_mean_part,
                vine_full_fvp[b].mean_action_rms, vine_full_fvp[b].log_std_change);
    std::fflush(stdout);
  }

  const auto gradients = [](const std::vector<BatchResult>& r) {
    std::vector<Eigen::VectorXd> g;
    for (const auto& x : r) g.push_back(x.gradient);
    return g;
  };
  const auto mean_of = [](const std::vector<BatchResult>& r, double BatchResult::*field) {
    double total = 0.0;
    for (const auto& x : r) total += x.*field;
    return total / static_cast<double>(r.size());
  };
  const std::vector<Eigen::VectorXd> gs = gradients(single), gv = gradients(vine);
  const double steps_single = mean_of(single, &BatchResult::simulator_steps);
  const double steps_vine = mean_of(vine, &BatchResult::simulator_steps);
  std::printf("\nblock       | scheme      | |E g|^2     | tr Cov g    | SNR per batch | SNR per 1M steps | cos(E g_vine, E g_sp)\n");
  std::string summary;
  struct Block {
    const char* name;
    int first, size;
  };
  for (const Block& bl : {Block{"all", 0, frozen.numParameters()},
                          Block{"network", 0, n_network}, Block{"log-std", n_network, n_log_std}}) {
    const auto bs = block(gs, bl.first, bl.size), bv = block(gv, bl.first, bl.size);
    const Moments ms = moments(bs), mv = moments(bv);
    const double cross = crossSignal(bs, bv);
    // NaN when a signal is not resolved (its unbiased estimate is not positive).
    const double cosine = ms.signal > 0.0 && mv.signal > 0.0
                              ? cross / std::sqrt(ms.signal * mv.signal)
                              : std::nan("");
    const double snr_s = ms.signal / ms.noise, snr_v = mv.signal / mv.noise;
    std::printf("%-11s | single path | %.4e | %.4e | %13.4f | %16.4f | %.3f\n", bl.name, ms.signal,
                ms.noise, snr_s, snr_s * 1e6 / steps_single, cosine);
    std::printf("%-11s | vine        | %.4e | %.4e | %13.4f | %16.4f |\n", bl.name, mv.signal,
                mv.noise, snr_v, snr_v * 1e6 / steps_vine);
    char line[320];
    std::snprintf(line, sizeof(line),
                  " %s_snr_sp=%.4g %s_snr_vine=%.4g %s_snr_sp_per_1M=%.4g %s_snr_vine_per_1M=%.4g "
                  "%s_cos=%.3f",
                  bl.name, snr_s, bl.name, snr_v, bl.name, snr_s * 1e6 / steps_single, bl.name,
                  snr_v * 1e6 / steps_vine, bl.name, cosine);
    summary += line;
  }
  const auto step_row = [&](const char* name, const std::vector<BatchResult>& r) {
    int accepted = 0;
    for (const auto& x : r) accepted += x.accepted;
    std::printf("%-28s | steps/batch %8.0f | accepted %d/%zu | line-search candidates %.2f | "
                "KL %.4f | mean part of KL %.4f | RMS dmu %.4f | d log std %+.4f\n",
                name, mean_of(r, &BatchResult::simulator_steps), accepted, r.size(),
                mean_of(r, &BatchResult::line_search_steps),
                mean_of(r, &BatchResult::step_kl), mean_of(r, &BatchResult::step_kl_mean_part),
                mean_of(r, &BatchResult::mean_action_rms), mean_of(r, &BatchResult::log_std_change));
  };
  std::printf("\nTRPO step at the frozen policy (delta %.3g), means over batches:\n",
              step_settings.max_kl);
  step_row("single path", single);
  step_row("vine", vine);
  step_row("vine, FVP on every state", vine_full_fvp);
  std::printf("\nrollout-set states minus trunk states, coordinate means in trunk std (mean over batches):\n");
  for (int i = 0; i < rollout_mean_gap.size(); ++i) std::printf(" %+.3f", rollout_mean_gap[i]);
  std::printf("\n");
  std::printf("VINECHECK batches=%d steps_sp=%.0f steps_vine=%.0f%s mean_kl_part_sp=%.4f "
              "mean_kl_part_vine=%.4f mean_kl_part_vine_fullfvp=%.4f dmu_sp=%.4f dmu_vine=%.4f "
              "dmu_vine_fullfvp=%.4f dlogstd_sp=%.4f dlogstd_vine=%.4f dlogstd_vine_fullfvp=%.4f\n",
              o.batches, steps_single, steps_vine, summary.c_str(),
              mean_of(single, &BatchResult::step_kl_mean_part),
              mean_of(vine, &BatchResult::step_kl_mean_part),
              mean_of(vine_full_fvp, &BatchResult::step_kl_mean_part),
              mean_of(single, &BatchResult::mean_action_rms),
              mean_of(vine, &BatchResult::mean_action_rms),
              mean_of(vine_full_fvp, &BatchResult::mean_action_rms),
              mean_of(single, &BatchResult::log_std_change),
              mean_of(vine, &BatchResult::log_std_change),
              mean_of(vine_full_fvp, &BatchResult::log_std_change));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return trpo_ros::tools::toolMain("vine_gradient_check", kUsage,
                                   [&] { return run(parse(argc, argv)); });
}
