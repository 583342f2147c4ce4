#pragma once
/// @file reward_normalizer.h
/// Reward normalisation as stable-baselines3's VecNormalize does it (RL-Zoo's
/// `normalize: true`), on the learner's side. Per worker (one stream of episodes), a
/// running discounted return
///   R <- gamma R + r_t,   R <- 0 after the step that ends an episode,
/// whose running variance (RunningMeanStd: mean 0, var 1, count 1e-4 initially; each
/// update merges a batch of values with Chan's parallel formula) scales the rewards:
///   r_t -> clip(r_t / sqrt(var + 1e-8), -clip, +clip),
/// var taken right after the update that included R_t. As in a VecEnv, the workers step
/// in lockstep: the t-th step of every worker's stream in an update is one update of the
/// statistics with those values, then those rewards are scaled. The returns carry from
/// one update to the next, since a worker's next batch continues its episode.
///
/// A batch's segments end at an episode's end (termination or truncation) except the
/// batch's last segment, which may be cut at the batch end instead; it ended its
/// episode iff the batch reports one episode return per segment (samplers.h).

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/core/batch.h"

namespace trpo_ros {

struct RewardNormalizerSettings {
  bool enabled = false;  ///< off: rewards reach the estimators as sampled
  /// Discount of the running return R (VecNormalize's default 0.99; RL-Zoo passes the
  /// algorithm's gamma instead, exp_manager.py). Need not be the trainer's gamma.
  double gamma = 0.99;
  double clip = 10.0;  ///< bound on |normalised reward| (VecNormalize's clip_reward)
};

/// The first setting out of range, named by its config key ("reward_normalization/clip
/// must be > 0, got 0"); empty when valid.
std::string rewardNormalizerSettingsProblem(const RewardNormalizerSettings& settings);

/// sb3's RunningMeanStd of a scalar: population variance, prior count 1e-4.
struct RunningMeanStd {
  double mean = 0.0;
  double var = 1.0;
  double count = 1e-4;
  /// Merges `values` (n >= 1): with delta = mean_b - mean, m = count + n,
  /// mean += delta n / m, var = (var count + var_b n + delta^2 count n / m) / m, count = m.
  void update(const Eigen::Ref<const Eigen::VectorXd>& values);
};

class RewardNormalizer {
 public:
  static constexpr double kEpsilon = 1e-8;  ///< in sqrt(var + eps)

  /// @throws std::invalid_argument on a bad setting (rewardNormalizerSettingsProblem).
  explicit RewardNormalizer(const RewardNormalizerSettings& settings = {});

  /// Updates the statistics with the batches' rewards and writes the normalised rewards
  /// of batch i into (*rewards)[i] (resized). Batches are in the order the learner merges
  /// them; the batches of one worker (ExperienceBatch::worker) in the order sampled.
  /// Strong guarantee: on an exception nothing changes.
  /// @throws std::invalid_argument naming the batch: no worker name, or an episode-return
  ///         count that is neither segments - 1 nor segments.
  void normalize(const std::vector<ExperienceBatch>& batches,
                 std::vector<Eigen::VectorXd>* rewards);

  const RewardNormalizerSettings& settings() const { return settings_; }
  const RunningMeanStd& statistics() const { return statistics_; }
  /// Running return per worker after its last step seen (0 once its episode ended).
  const std::map<std::string, double>& returns() const { return returns_; }
  /// The divisor now, sqrt(var + eps).
  double scale() const;

  /// Restores a state read from statistics() and returns() (a checkpoint).
  /// @throws std::invalid_argument on a non-finite value, var < 0 or count <= 0.
  void setState(const RunningMeanStd& statistics, const std::map<std::string, double>& returns);

 private:
  RewardNormalizerSettings settings_;
  RunningMeanStd statistics_;
  std::map<std::string, double> returns_;
};

}  // namespace trpo_ros
