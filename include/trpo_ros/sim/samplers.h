#pragma once
/// @file samplers.h
/// The paper's two sampling schemes (section 5) on an Environment with a
/// StochasticPolicy: single path (5.1) and vine (5.2, Table 2's knobs).
///
/// Both are deterministic given (seed, worker_id) and the sequence of batches asked: the
/// worker id selects independent streams for reset noise, policy noise and vine choices,
/// so workers with the same seed never share noise. Batches are sized once per batch; the
/// step loops allocate nothing.
///
/// Episodes continue across batches (as the vectorised environments of the reference
/// implementations do): a batch ends wherever its step count is reached, its last
/// segment is cut there (non-terminal: the trainer bootstraps from the value of its
/// final observation), and the next batch continues the same episode, under whatever
/// policy it is given. So the states a batch visits do not depend on how many workers
/// share a batch or how long each share is. An episode's undiscounted return is reported
/// once, in the batch where the episode ends, summed over all its steps.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/core/batch.h"
#include "trpo_ros/core/policy.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/random.h"

namespace trpo_ros {

/// The episode a sampler is in the middle of, carried from one batch to the next.
struct EpisodeProgress {
  bool in_progress = false;    ///< false: the next step starts a new episode from a reset
  int steps = 0;               ///< environment steps of the episode so far
  double episode_return = 0.0; ///< its undiscounted return so far
};

/// Single-path settings.
struct SinglePathSettings {
  int num_steps = 1000;          ///< environment steps per batch
  std::uint64_t seed = 0;        ///< base seed
  std::uint64_t worker_id = 0;   ///< enters every noise stream
  /// true: the episode in progress at the end of a batch continues in the next one.
  /// false: every batch starts from a reset (the behaviour before episodes persisted;
  /// the states sampled then depend on the batch length).
  bool continue_episodes = true;
};

/// Single path (section 5.1): each batch runs num_steps environment steps with the
/// policy, continuing the episode in progress (a reset starts the first one) and
/// resetting after each termination or truncation (episode limit). Segments end at
/// termination (terminal), truncation or the end of the batch (both non-terminal:
/// bootstrap); per step the behaviour policy's distribution parameters are stored, per
/// episode that ended in the batch its undiscounted return over all its steps.
class SinglePathSampler {
 public:
  /// `environment` is not owned and must outlive the sampler; its reset-noise
  /// generator is re-seeded from (seed, worker_id).
  /// @throws std::invalid_argument if num_steps < 1.
  SinglePathSampler(Environment* environment, const SinglePathSettings& settings);

  /// One batch with `policy` (its act() draws the actions) into `batch`, overwritten.
  /// @throws std::invalid_argument if the policy does not fit the environment's task.
  void sample(StochasticPolicy* policy, PathBatch* batch);

  /// Steps of the following batches; the streams and the episode in progress go on.
  /// @throws std::invalid_argument if num_steps < 1.
  void setNumSteps(int num_steps);

  const SinglePathSettings& settings() const { return settings_; }
  /// The episode the next batch continues.
  const EpisodeProgress& episode() const { return episode_; }

 private:
  Environment* environment_;
  SinglePathSettings settings_;
  Rng noise_rng_;
  Eigen::VectorXd noise_;
  EpisodeProgress episode_;
};

/// Vine settings: the paper's Table 2 knobs (defaults: its hopper/walker column).
struct VineSettings {
  int num_trunks = 16;            ///< trunk rollouts per batch ("number of sampling rollouts")
  int trunk_length = 1000;        ///< environment steps per trunk (resets inside on episode end)
  /// true: each trunk continues the episode where the previous trunk (of this batch or
  /// the last one) stopped. false: every trunk starts from a reset.
  bool continue_episodes = true;
  int q_values_per_batch = 2500;  ///< rollout-set size x actions_per_state
  /// K ("rollouts per state"). Continuous tasks: K actions drawn from the policy.
  /// Discrete tasks: must equal the number of actions; each action once (eq. 15).
  int actions_per_state = 4;
  int rollout_length = 100;       ///< H: environment steps per branch, the first being its action
  double gamma = 0.99;            ///< discount of the branch returns
  std::uint64_t seed = 0;         ///< base seed
  std::uint64_t worker_id = 0;    ///< enters every noise stream
};

/// Vine (section 5.2). Per batch: num_trunks trunks of trunk_length steps with the
/// policy (stored as path data, as single path would, each trunk a segment cut at its
/// end; the trunks continue one episode after another across trunks and batches); a
/// rollout set of
/// q_values_per_batch / K states drawn uniformly without replacement from all trunk
/// states; at each, K actions, each followed by a branch of rollout_length steps:
///   Q(s_n, a_k) = sum_{t=0}^{H-1} gamma^t r_t,   r_0 from a_k, then the policy,
/// stopping at termination (value 0 after) and ignoring the episode limit (it is not
/// part of the state). The K branches of a state share common random numbers: the same
/// policy-noise sequence, so Q differences reflect the actions, not the noise.
class VineSampler {
 public:
  /// `environment` is not owned and must outlive the sampler; its reset-noise
  /// generator is re-seeded from (seed, worker_id).
  /// @throws std::invalid_argument on non-positive sizes, gamma outside [0, 1], or a
  /// rollout set larger than the trunk states.
  VineSampler(Environment* environment, const VineSettings& settings);

  /// One batch into `batch->paths` (trunks; simulator_steps counts branches too) and
  /// `batch->vine`; policy_version is left as is.
  /// @throws std::invalid_argument if the policy does not fit the task, or K does not
  /// equal the number of actions of a discrete task.
  void sample(StochasticPolicy* policy, ExperienceBatch* batch);

  /// Branch returns of given actions (action size x K) from a saved state: branch k
  /// restores `state`, applies column k, then follows the policy with noise from a
  /// generator seeded by crn_seed, identical for every branch. q: K (resized).
  /// @return environment steps spent.
  std::uint64_t evaluateActions(const SimSnapshot& state,
                                const Eigen::Ref<const Eigen::MatrixXd>& actions,
                                std::uint64_t crn_seed, int rollout_length,
                                StochasticPolicy* policy, Eigen::VectorXd* q);

  /// What RolloutFromState.srv asks: K actions at the saved state (policy samples, or
  /// every action of a discrete task) and their branch returns, all drawn from `seed`
  /// alone, so the same request gives the same answer. actions: action size x K,
  /// q: K (both resized). @return environment steps spent.
  std::uint64_t rolloutFromState(const SimSnapshot& state, int actions_per_state,
                                 int rollout_length, std::uint64_t seed,
                                 StochasticPolicy* policy, Eigen::MatrixXd* actions,
                                 Eigen::VectorXd* q);

  /// Batch sizes of the following batches (num_trunks, trunk_length, q_values_per_batch,
  /// actions_per_state, rollout_length, gamma, continue_episodes); the seed and worker id
  /// of `settings` are ignored: the streams and the episode in progress go on.
  /// @throws std::invalid_argument as the constructor; the sampler is then unchanged.
  void setBatchSettings(const VineSettings& settings);

  const VineSettings& settings() const { return settings_; }
  /// Rollout-set size per batch: q_values_per_batch / actions_per_state.
  int numStates() const;
  /// The episode the next batch's first trunk continues.
  const EpisodeProgress& episode() const { return episode_; }

 private:
  static void checkSettings(const VineSettings& settings);
  void checkActionsPerState(int actions_per_state) const;
  /// K actions at a state whose policy distribution is `distribution`.
  void proposeActions(const Eigen::Ref<const Eigen::VectorXd>& distribution, int actions_per_state,
                      StochasticPolicy* policy, Rng* rng, Eigen::Ref<Eigen::MatrixXd> actions);
  /// One branch from the environment's current state; adds its steps to *steps.
  double branchReturn(const Eigen::Ref<const Eigen::VectorXd>& action, Rng noise_rng,
                      int rollout_length, StochasticPolicy* policy, std::uint64_t* steps);

  Environment* environment_;
  VineSettings settings_;
  Rng trunk_rng_;   ///< policy noise along the trunks
  Rng choice_rng_;  ///< rollout-set choice, branch actions, common-random-number seeds
  std::vector<int> rollout_set_;  ///< trunk columns of the chosen states, ascending
  std::vector<SimSnapshot> states_;  ///< their snapshots
  Eigen::VectorXd noise_;
  Eigen::VectorXd branch_distribution_;
  Eigen::VectorXd branch_action_;
  EpisodeProgress episode_;
  SimSnapshot trunk_end_;  ///< where the trunks stopped: the branches move the environment
};

}  // namespace trpo_ros
