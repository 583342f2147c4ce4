#pragma once
/// @file batch_conversions.h
/// ExperienceBatch (core/batch.h) <-> trpo_ros/TrajectoryBatch. The message flattens
/// each matrix sample after sample, which is exactly the memory order of a column-major
/// Eigen matrix with one sample per column, so both directions are plain copies.

#include <string>

#include <trpo_ros/TrajectoryBatch.h>
#include <trpo_ros/core/batch.h>

namespace trpo_ros {

/// Sizes a receiver expects of every batch (the policy's architecture).
struct BatchShape {
  int observation_size = 0;   ///< floats per observation
  int action_size = 0;        ///< floats per action (1 for categorical)
  int distribution_size = 0;  ///< floats per behaviour distribution
};

/// Writes @p batch into a message. Sizes are taken from the matrices' row counts
/// (observation_size from paths.observations, etc.); the vine arrays stay empty when
/// batch.vine has no states.
/// @param worker name of the sending rollout node, @param task its task name.
trpo_ros::TrajectoryBatch toMsg(const ExperienceBatch& batch, const std::string& worker,
                                const std::string& task);

/// Reads and validates a message: every array length against the declared sizes
/// (multiplied in 64 bits, so a hostile header cannot overflow), segment ends strictly
/// increasing and ending at num_steps, one flag and one final observation per segment,
/// the vine arrays consistent with vine_states and K, and every number finite.
/// @throws std::invalid_argument whose message names the field and the problem.
ExperienceBatch fromMsg(const trpo_ros::TrajectoryBatch& msg);

/// Throws std::invalid_argument unless the message's sizes equal @p expected (a batch
/// of another task or architecture must never reach the update).
void checkShape(const trpo_ros::TrajectoryBatch& msg, const BatchShape& expected);

}  // namespace trpo_ros
