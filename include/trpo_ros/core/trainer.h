#pragma once
/// @file trainer.h
/// The learner's algorithm, ROS-free, one iteration at a time: the learner node, the
/// benchmarks and the tests all train through this class.
///
/// One update(batches), all batches sampled by the current policy version:
///  1. Observation statistics: the batches' raw path observations are merged into the
///     policy's normaliser (ObservationNormalizer::update, parallel Welford). This
///     happens BEFORE the step, so the step is taken on observations normalised
///     exactly as the new policy will normalise them when it samples: the
///     policy published after update() is (theta_new, normaliser_new), and the KL bound
///     holds between it and (theta_old, normaliser_new). The behaviour policy was
///     (theta_old, normaliser_old); IterationResult::behaviour_kl reports how far the
///     normaliser change alone moved it (baselines' trpo_mpi makes the same choice).
///     With normalize_as_sampled the merge comes after the normalised copies instead:
///     pi_old is then the behaviour policy (behaviour_kl 0) and the KL bound holds under
///     normaliser_old, as in sb3, whose buffers keep the observations as normalised when
///     sampled.
///     With reward_normalization enabled (single path), the batches' rewards are then
///     scaled by the running return statistics, updated with these rewards first
///     (RewardNormalizer::normalize); steps 2 and 4 see only the scaled rewards.
///  2. Single path: V at every observation and at each segment's final observation;
///     GAE(gamma, lambda) advantages (estimators.h), standardised if asked; the value
///     targets are the TD(lambda) returns A + V. Vine: the branch returns Q of each
///     state, estimator eq. 15 (categorical policy with one branch per action) or eq. 16.
///  3. trpoUpdate (trpo.h) from theta_old; pi_old is recomputed at theta_old under the
///     normaliser of step 1 so the step starts at KL = 0.
///  4. Single path: the value function is fitted AFTER the advantages were computed, on
///     this batch (modular_rl's order: advantages never use a V fitted to their own data).
///
/// Checkpoints hold the complete state (policy, exact normaliser moments, value function
/// with its Adam state, counters, seed, and the reward statistics with every worker's
/// running return when rewards are normalised): a trainer restored from one makes bit-identical
/// updates to one that never stopped. All randomness is derived from (seed, iteration).

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/core/batch.h"
#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/reward_normalizer.h"
#include "trpo_ros/core/trpo.h"
#include "trpo_ros/core/value_function.h"

namespace trpo_ros {

struct TrainerSettings {
  double gamma = 0.99;       ///< discount (paper: 0.99)
  double gae_lambda = 0.97;  ///< GAE lambda (modular_rl battery: 0.97)
  /// Step rule, max_kl, CG iterations, damping, FVP subsample, line search. fvp_seed is
  /// replaced every iteration by one derived from (seed, iteration).
  TrpoSettings trpo;
  ValueFunctionSettings value_function;  ///< baseline for GAE (single path only)
  bool standardize_advantages = true;    ///< A -> (A - mean) / std before the step (single path)
  /// Merge each batch into the observation statistics. When false the normaliser keeps
  /// its initial state: the identity, still clipped at architecture.observation_clip.
  bool normalize_observations = true;
  /// The step and the value fit see the observations normalised as the behaviour policy
  /// saw them (normaliser_old; sb3's order), and the batch enters the statistics after
  /// them; false: under normaliser_new (step 1 of the file comment). The published
  /// policy is (theta_new, normaliser_new) either way.
  bool normalize_as_sampled = false;
  /// Single path: rewards divided by the running std of a discounted return and clipped
  /// before GAE and the value targets (sb3's VecNormalize; reward_normalizer.h). Reported
  /// episode returns stay in task units. Off by default.
  RewardNormalizerSettings reward_normalization;
  /// Both networks' initial weights orthogonal (WeightInit::kOrthogonal: gain sqrt(2) in
  /// hidden layers), as sb3's ortho_init; false: normc rows. Only the initial theta
  /// depends on it (a checkpoint carries its own).
  bool orthogonal_init = false;
};

/// The first setting out of its range, named by its config key with its value
/// ("trpo/fvp_threads must be in [1, 64], got 0"); empty when every setting is valid.
/// The Trainer refuses such settings at construction, before any update.
std::string trainerSettingsProblem(const TrainerSettings& settings);

/// What one update did; the fields of trpo_ros/TrainingStats that the learner knows.
struct IterationResult {
  std::uint64_t iteration = 0;       ///< 1-based index of this iteration
  std::uint32_t policy_version = 0;  ///< version after it
  std::uint64_t env_steps = 0;       ///< environment steps consumed so far, vine branches included
  std::uint64_t batch_env_steps = 0; ///< steps of this iteration's batches
  int episodes = 0;                  ///< episodes completed in this iteration's batches
  double mean_return = 0.0;          ///< their mean undiscounted return; NaN if none
  int samples = 0;                   ///< state-action samples in the surrogate
  TrpoStats trpo;                    ///< KL, entropy, surrogate, CG, line search, accepted
  /// Mean KL(behaviour || pi_old under the new normaliser) over the surrogate's states.
  double behaviour_kl = 0.0;
  double value_loss_before = 0.0;  ///< MSE of V on this batch's targets before the fit (NaN: vine)
  double value_loss = 0.0;         ///< after the fit (NaN: vine)
  double advantage_seconds = 0.0;  ///< normaliser, values and GAE (or vine batch)
  double policy_seconds = 0.0;     ///< trpoUpdate
  double value_seconds = 0.0;      ///< value-function fit
  double update_seconds = 0.0;     ///< all of update()
};

/// A trainer checkpoint that cannot be read, written or restored (malformed, corrupted,
/// or made by a trainer of another architecture); the message names the file and the
/// problem.
class CheckpointError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class Trainer {
 public:
  /// Builds the policy (StochasticPolicy(architecture, seed)) and the value function.
  /// @throws std::invalid_argument on a bad architecture or setting.
  Trainer(const PolicyArchitecture& architecture, const TrainerSettings& settings,
          std::uint64_t seed);

  /// One iteration on the batches of the current policy version (one per worker).
  /// Batches are all single path or all vine (vine.numStates() > 0); single-path
  /// batches must hold at least one step. All or nothing: every batch is checked before
  /// anything changes, and the new state (normaliser, advantages, value targets, policy
  /// and value-function parameters) is checked to be finite before it is kept; on an
  /// exception the trainer is unchanged (bit for bit, counters included).
  /// @throws std::invalid_argument naming the batch and the problem (wrong version,
  ///         sizes, a non-finite number, mixed modes, no data), or the state the
  ///         batches would have made non-finite (finite but absurd values, e.g. 1e300).
  IterationResult update(const std::vector<ExperienceBatch>& batches);

  /// update() in two parts, for a learner that publishes the new policy before the value
  /// fit so that sampling the next batch overlaps it: updatePolicy() is steps 1-3 (the
  /// policy, normaliser and counters change; the result's value fields are not set yet)
  /// and fitValueFunction() is step 4. The fit only affects the next iteration's
  /// advantages, so updatePolicy() then fitValueFunction() is bit-identical to update().
  /// updatePolicy() leaves the trainer unchanged when it throws (as update()).
  /// @throws std::invalid_argument as update(), or if a value fit is still pending.
  IterationResult updatePolicy(const std::vector<ExperienceBatch>& batches);
  /// Fits the value function on the last updatePolicy()'s batch (nothing for vine) and
  /// completes *result (value_loss_before, value_loss, value_seconds, update_seconds).
  /// The fit runs on a copy that replaces the value function only when it succeeded: on
  /// an exception the value function is as it was, and the fit is no longer pending.
  /// @throws std::invalid_argument if no fit is pending, or the fit rejects its data.
  void fitValueFunction(IterationResult* result);
  /// True between updatePolicy() and fitValueFunction().
  bool valueFitPending() const { return value_fit_pending_; }

  /// Moves `other`'s update buffers (a cache: the results do not depend on them) into
  /// this trainer, so that a copy updates without allocating them again; `other` keeps
  /// working and allocates them anew if it updates again. A copy of a trainer starts
  /// without them.
  void takeBuffers(Trainer* other) { std::swap(buffers_, other->buffers_); }

  /// The current policy (theta and normaliser): what workers should sample with next.
  const StochasticPolicy& policy() const { return policy_; }
  const ValueFunction& valueFunction() const { return value_function_; }
  /// The reward statistics (they change only when settings().reward_normalization.enabled).
  const RewardNormalizer& rewardNormalizer() const { return reward_normalizer_; }
  const TrainerSettings& settings() const { return settings_; }
  /// Version of policy(): 0 initially, +1 per update (also when the step was rejected:
  /// the normaliser still changed).
  std::uint32_t policyVersion() const { return policy_version_; }
  std::uint64_t iteration() const { return iteration_; }  ///< updates done
  std::uint64_t envSteps() const { return env_steps_; }

  /// Writes the complete trainer state atomically (atomic_file.h).
  /// @throws CheckpointError on an I/O error; std::invalid_argument while a value fit is
  ///         pending (the state would mix two iterations).
  void saveCheckpoint(const std::string& path) const;
  /// The bytes saveCheckpoint writes (for writes that must go with others, all or
  /// nothing: iteration_outputs.h).
  std::vector<std::uint8_t> checkpointBytes() const;
  /// Restores a state written by saveCheckpoint from a trainer with the same
  /// architecture and value-function layout. Leaves *this unchanged on error.
  /// @throws CheckpointError naming the file and the problem.
  void loadCheckpoint(const std::string& path);
  /// loadCheckpoint from bytes already read; `context` (a file name) prefixes errors.
  /// @throws CheckpointError naming the problem.
  void loadCheckpointBytes(const std::vector<std::uint8_t>& bytes, const std::string& context);

 private:
  /// loadCheckpointBytes; errors are BinaryFormatError.
  void restoreCheckpoint(const std::vector<std::uint8_t>& bytes, const std::string& context);
  void checkBatches(const std::vector<ExperienceBatch>& batches, bool* vine) const;
  /// updatePolicy() after the checks; leaves the value fit pending.
  IterationResult step(const std::vector<ExperienceBatch>& batches, bool vine,
                       std::chrono::steady_clock::time_point start);
  /// Merges the batches' path observations into the normaliser, then checkStateFinite()
  /// (a normaliser the batches made non-finite is named before anything uses it).
  void mergeObservationStatistics(const std::vector<ExperienceBatch>& batches);
  /// Throws std::invalid_argument naming the first non-finite part of the state.
  void checkStateFinite() const;

  PolicyArchitecture architecture_;
  TrainerSettings settings_;
  std::uint64_t seed_;
  StochasticPolicy policy_;
  ValueFunction value_function_;
  RewardNormalizer reward_normalizer_;
  std::vector<Eigen::VectorXd> scaled_rewards_;  ///< per batch, when rewards are normalised
  std::uint32_t policy_version_ = 0;
  std::uint64_t iteration_ = 0;
  std::uint64_t env_steps_ = 0;
  // Buffers of trpoUpdate, reused: batches have the same size every iteration. A cache
  // only, not part of the state or a checkpoint, so a copy of the trainer starts without
  // them (some 4 KB per sample: copying them took longer than the update itself at
  // 25,000 samples, `./trpo bench update`'s trainer_copy_ms); takeBuffers moves them.
  struct Buffers {
    Buffers() = default;
    Buffers(const Buffers&) {}
    Buffers& operator=(const Buffers&) { return *this; }
    Buffers(Buffers&&) = default;
    Buffers& operator=(Buffers&&) = default;
    TrpoWorkspace trpo;
  };
  Buffers buffers_;
  // The value fit between updatePolicy() and fitValueFunction(): its data, the policy
  // part's time (for update_seconds), and the copy the fit runs on.
  bool value_fit_pending_ = false;
  bool pending_vine_ = false;
  Eigen::MatrixXd pending_observations_;
  Eigen::VectorXd pending_targets_;
  double pending_policy_part_seconds_ = 0.0;
  ValueFunction spare_value_function_;
};

}  // namespace trpo_ros
