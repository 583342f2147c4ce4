#pragma once
/// @file batch.h
/// Experience as the samplers produce it and the learner consumes it. One sample per
/// column (Drake's convention); the same layout travels in trpo_ros/TrajectoryBatch.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace trpo_ros {

/// Single-path experience: consecutive path segments of one behaviour policy.
struct PathBatch {
  Eigen::MatrixXd observations;   ///< observation_size x num_steps, raw (not normalised)
  Eigen::MatrixXd actions;        ///< action_size x num_steps (categorical: 1 row, the index)
  Eigen::VectorXd rewards;        ///< num_steps
  Eigen::MatrixXd distributions;  ///< distribution_size x num_steps, behaviour policy's parameters
  /// Segment i covers samples [segment_ends[i-1], segment_ends[i]); the last end is num_steps.
  std::vector<int> segment_ends;
  /// Per segment: true when it ended by termination (the value after it is 0); false when
  /// it was truncated at the episode limit or cut at the end of the batch (bootstrap).
  std::vector<bool> segment_terminal;
  Eigen::MatrixXd final_observations;  ///< observation_size x segments, after each segment's last step
  std::vector<double> episode_returns; ///< undiscounted returns of episodes completed in the batch
  std::uint64_t simulator_steps = 0;   ///< environment steps spent, vine branches included

  int numSteps() const { return static_cast<int>(rewards.size()); }
};

/// Vine experience (paper section 5.2): for each state of the rollout set, K actions
/// each followed by a rollout sharing common random numbers.
struct VineBatch {
  int actions_per_state = 0;      ///< K
  Eigen::MatrixXd observations;   ///< observation_size x num_states
  Eigen::MatrixXd actions;        ///< action_size x (num_states * K), state-major
  Eigen::MatrixXd distributions;  ///< distribution_size x num_states, policy at each state
  Eigen::VectorXd q;              ///< num_states * K discounted branch returns

  int numStates() const { return static_cast<int>(observations.cols()); }
};

/// What one worker sends for one policy version.
struct ExperienceBatch {
  std::uint32_t policy_version = 0;
  /// The worker that sampled it (TrajectoryBatch.worker): its batches continue one stream
  /// of episodes, which reward normalisation follows (reward_normalizer.h).
  std::string worker;
  PathBatch paths;  ///< trunk paths (vine) or all data (single path)
  VineBatch vine;   ///< empty in single-path mode
};

}  // namespace trpo_ros
