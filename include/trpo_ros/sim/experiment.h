#pragma once
/// @file experiment.h
/// One run of the paper's section 8.1 comparison (one task, one algorithm, one seed),
/// in-process and ROS-free: what `trpo_experiment` and `./trpo paper` run.
///
/// The TRPO variants train with the SAME Trainer (trainer.h) as the learner node, on
/// batches from the same samplers (samplers.h); only the transport differs (one process,
/// one sampler, no ROS). Algorithms:
///  - single_path, vine: TRPO (StepRule::kTrpo) with single-path or vine batches;
///  - natural_gradient: single path with StepRule::kNaturalGradientFixedStep
///    (trpo.natural_step_size is the fixed step 1/lambda);
///  - empirical_fisher, max_kl: single path with StepRule::kEmpiricalFisher / kMaxKl;
///  - cem, cma_es: derivative-free search (derivative_free.h) over the policy NETWORK's
///    parameters (the Gaussian log-std does not enter a mean-action policy, so it is left
///    out of the search). The score of a candidate theta is the undiscounted return of its
///    deterministic policy (mean action; argmax for a discrete task) over ONE episode from
///    a reset of the training environment; the observation normaliser stays the identity
///    (clipped at policy.observation_clip). One iteration = one generation.
///
/// Every simulated environment step counts in env_steps: single-path batches, vine trunks
/// and branches, CEM/CMA candidate episodes. The evaluation episodes below do not (no
/// algorithm learns from them).
///
/// Evaluation, the same metric for every algorithm: after each iteration, the mean
/// undiscounted return of the current policy's mean action (TRPO: the trained policy;
/// CEM/CMA: the search mean) over eval_episodes episodes from resets of a separate
/// environment whose reset noise is re-seeded identically every iteration, so successive
/// evaluations start from the same states. It runs the task's nominal model
/// (EnvironmentSettings::nominal: a task's randomization, observation noise, action delay
/// and pushes are for training).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/core/derivative_free.h"
#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/core/trainer.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/samplers.h"
#include "trpo_ros/sim/training_parameters.h"

namespace trpo_ros {

/// Everything one run needs: the learner's training knobs (training_parameters.h, set by
/// their names with setExperimentParameter()) and the run's own settings. Of the knobs,
/// trainer.trpo.step_rule is set from the algorithm, vine.gamma and vine.seed from
/// trainer.gamma and seed, and policy's distribution and sizes from the task.
struct ExperimentSettings : TrainingParameters {
  std::string task = "cartpole";         ///< task name (config/tasks/<task>.yaml)
  std::string task_file;                 ///< a task file instead of the name
  std::string algorithm = "single_path"; ///< one of experimentAlgorithms()
  std::uint64_t seed = 0;                ///< policy initialisation, sampling, search
  std::string task_directory;            ///< folder of <task>.yaml; empty: the built-in tasks
  int eval_episodes = 3;                 ///< mean-action evaluation episodes per evaluation
  int eval_every = 1;                    ///< evaluate every this many iterations and at the end
  /// The samplers' continue_episodes (samplers.h): false starts every batch (every vine
  /// trunk) from a reset, the samplers' behaviour before episodes persisted, to compare.
  bool continue_episodes = true;
  /// Single path: samplers whose batches make one iteration's, each of
  /// ceil(batch_steps / workers) steps in an environment and noise streams of its own
  /// (worker ids 0 .. workers-1), merged in worker order: the training graph's rollout
  /// nodes when their batches arrive in that order (`./trpo train --workers N`).
  int workers = 1;
  CemSettings cem;                       ///< cem only
  CmaEsSettings cma_es;                  ///< cma_es only
};

/// The algorithm names: single_path, vine, natural_gradient, empirical_fisher, max_kl,
/// cem, cma_es.
const std::vector<std::string>& experimentAlgorithms();
/// cem and cma_es: searches over the network's parameters, with no trained policy.
bool isDerivativeFree(const std::string& algorithm);

/// Sets one setting by the learner's parameter name (a name of forEachTrainingParameter:
/// "batch_steps", "gamma", "trpo/max_kl", "vine/trunks", "policy/hidden_sizes", ...;
/// config/<task>.yaml flattened with '/') or by a derivative-free name ("cem/population",
/// "cem/elite_fraction", "cem/initial_std", "cem/extra_std", "cem/extra_std_generations",
/// "cma_es/population", "cma_es/initial_sigma"), "continue_episodes" or "workers". Values are text
/// as in YAML: numbers, true/false, lists "[64, 64]". "trpo/step_rule" and the learner's transport keys
/// (transportParameterNames()) are accepted and ignored: a run sets them itself.
/// @throws std::invalid_argument naming the key for an unknown key or a bad value.
void setExperimentParameter(const std::string& key, const std::string& value,
                            ExperimentSettings* settings);

/// One iteration's numbers: the learner's progress.csv columns plus the evaluation.
struct ExperimentRow {
  IterationResult result;         ///< TRPO: the Trainer's; CEM/CMA: counters, NaN statistics
  double wall_seconds = 0.0;      ///< since the run started
  double sampling_seconds = 0.0;  ///< simulation of this iteration (CEM/CMA: candidate episodes)
  double eval_return = 0.0;       ///< mean-action return of the current policy / search mean
                                  ///< (NaN in an iteration without evaluation, see eval_every)
};

/// progress.csv header: the learner's columns (learner_ros.h), then eval_return.
const std::string& experimentProgressHeader();
/// One CSV line (with its newline) for a row, every double exact (exactNumber).
std::string experimentProgressLine(const ExperimentRow& row);

class Experiment {
 public:
  /// Loads the task, builds the trainer or the search. @throws std::invalid_argument for
  /// an unknown algorithm or a bad setting; ModelError for a model that does not load.
  explicit Experiment(const ExperimentSettings& settings);
  ~Experiment();
  Experiment(const Experiment&) = delete;
  Experiment& operator=(const Experiment&) = delete;

  /// True once the budget (iterations, or total_steps) is spent.
  bool done() const;
  /// One iteration: sample (or score a generation), update, evaluate.
  ExperimentRow step();

  const ExperimentSettings& settings() const { return settings_; }
  /// Steps of every environment of the run that diverged so far (StepResult::diverged).
  std::int64_t divergences() const;
  std::uint64_t iteration() const { return iteration_; }
  std::uint64_t envSteps() const { return env_steps_; }
  /// Parameters searched (CEM/CMA) or trained (TRPO: the whole theta).
  int numParameters() const;
  /// Mean undiscounted return of `theta`'s mean-action policy over eval_episodes.
  double evaluate(const Eigen::Ref<const Eigen::VectorXd>& theta);
  /// The trained policy as the learner's policy.trpo would hold it (deployable_policy.h),
  /// for policy_node or `./trpo deploy`. TRPO algorithms only.
  /// @throws std::invalid_argument for cem and cma_es (a search, not one trained policy).
  PolicyFileContents policyFile() const;

 private:
  bool derivativeFree() const;
  /// Mean-action return of `theta` if this iteration evaluates (eval_every), else NaN.
  double evaluateIfDue(const Eigen::Ref<const Eigen::VectorXd>& theta);
  /// One episode of the mean action of eval_policy_ on `environment`; adds its steps.
  double episodeReturn(Environment* environment, std::uint64_t* steps);
  ExperimentRow trpoStep();
  ExperimentRow derivativeFreeStep();

  ExperimentSettings settings_;
  std::unique_ptr<Environment> environment_;       ///< training samples / candidate episodes
  std::unique_ptr<Environment> eval_environment_;  ///< evaluation episodes only
  std::unique_ptr<Trainer> trainer_;
  /// Single path: workers 1.. sample in environments of their own (worker 0 in environment_).
  std::vector<std::unique_ptr<Environment>> worker_environments_;
  std::vector<std::unique_ptr<SinglePathSampler>> single_path_;  ///< one per worker
  std::unique_ptr<VineSampler> vine_;
  std::unique_ptr<CrossEntropyMethod> cem_;
  std::unique_ptr<CmaEs> cma_es_;
  std::unique_ptr<StochasticPolicy> eval_policy_;  ///< scratch policy for mean-action episodes
  Eigen::VectorXd candidate_theta_;  ///< full theta of a candidate: [searched; log-std]
  Eigen::VectorXd action_;
  std::uint64_t iteration_ = 0;
  std::uint64_t env_steps_ = 0;
  double start_seconds_ = 0.0;
};

}  // namespace trpo_ros
