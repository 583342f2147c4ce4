#pragma once
/// @file estimators.h
/// Return and advantage estimators on single-path experience (paper section 5.1;
/// GAE: Schulman et al. 2016, "High-dimensional continuous control using generalized
/// advantage estimation").
///
/// A PathBatch holds consecutive segments. A segment that ended by termination has
/// value 0 after its last step. A segment that was truncated at the episode limit or
/// cut at the end of the batch did not end the episode: its tail is bootstrapped with
/// the value of its final observation, V(final_observations.col(i)).

#include <Eigen/Core>

#include "trpo_ros/core/batch.h"

namespace trpo_ros {

/// Checks the segment bookkeeping of `paths`: rewards, observations and actions agree
/// on num_steps; segment_ends is strictly increasing, positive, and ends at num_steps;
/// segment_terminal and final_observations have one entry (column) per segment.
/// An empty batch (0 steps, 0 segments) is valid.
/// @throws std::invalid_argument naming the inconsistency.
void checkSegments(const PathBatch& paths);

/// Discounted returns to go (paper 5.1), per segment s covering [b, e):
///   R_t = sum_{l=0}^{e-1-t} gamma^l r_{t+l} + gamma^{e-t} B_s,
/// with B_s = 0 for a terminal segment and B_s = final_values(s) otherwise.
/// @param gamma discount in [0, 1].
/// @param final_values one value per segment, V(final_observations.col(s)); entries of
///        terminal segments are ignored.
/// @param returns resized to num_steps.
/// @throws std::invalid_argument on inconsistent sizes or gamma outside [0, 1].
void discountedReturns(const PathBatch& paths, double gamma,
                       const Eigen::Ref<const Eigen::VectorXd>& final_values,
                       Eigen::VectorXd* returns);

/// Generalized advantage estimation GAE(gamma, lambda), per segment [b, e):
///   delta_t = r_t + gamma V_{t+1} - V(s_t),   A_t = sum_{l>=0} (gamma lambda)^l delta_{t+l},
/// where V_{t+1} = V(s_{t+1}) inside the segment and, after its last step, 0 for a
/// terminal segment and final_values(s) otherwise. lambda = 1 gives returns-to-go
/// minus V; lambda = 0 gives the TD error delta_t.
/// @param values V(s_t) for every step, num_steps.
/// @param final_values one value per segment (ignored for terminal segments).
/// @param advantages resized to num_steps.
/// @param lambda_returns optional (nullptr to skip), resized to num_steps: the
///        TD(lambda) value targets A_t + V(s_t).
/// @throws std::invalid_argument on inconsistent sizes or gamma, lambda outside [0, 1].
void generalizedAdvantages(const PathBatch& paths, double gamma, double lambda,
                           const Eigen::Ref<const Eigen::VectorXd>& values,
                           const Eigen::Ref<const Eigen::VectorXd>& final_values,
                           Eigen::VectorXd* advantages,
                           Eigen::VectorXd* lambda_returns = nullptr);

/// Standardises in place to mean 0 and standard deviation 1 (population std, with
/// 1e-8 added to it so a constant vector becomes all zeros rather than NaN).
/// @throws std::invalid_argument if `values` is empty or holds a non-finite number.
void standardize(Eigen::VectorXd* values);

}  // namespace trpo_ros
