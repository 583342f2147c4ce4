#pragma once
/// @file experience_screen.h
/// Screening of experience before it may touch the learner's state. A batch that came
/// over the network (any node of a ROS 1 master may publish on /trajectories) is
/// rejected, with the field, entry, value and bound named, when it holds a value the
/// task cannot produce or when it is not what the policy version it claims produced:
///  - observations (path, final, vine): |o_i| <= bounds.observation(i) per entry;
///  - rewards: |r| <= bounds.reward per environment step; episode returns:
///    |G| <= bounds.episode_return; vine Q-values: |Q| <= bounds.q;
///  - behaviour distributions: equal (to bounds.distribution_tolerance, relative and
///    absolute) to the screening policy's own at the batch's observations, so they are
///    the claimed version's and not made up;
///  - actions: Gaussian, |a_j - mean_j| <= bounds.action_sigmas std_j (the samplers
///    draw N(0, 1) by Box-Muller from 53-bit uniforms, at most sqrt(2 ln 2^53) = 8.6
///    standard deviations from the mean); categorical, an integer index in [0, K).
/// experience_bounds.h (trpo_sim) derives the bounds of a task.

#include <limits>

#include <Eigen/Core>

#include "trpo_ros/core/batch.h"
#include "trpo_ros/core/policy.h"

namespace trpo_ros {

/// Largest magnitudes a task can produce, per field (see experience_bounds.h).
struct ExperienceBounds {
  Eigen::VectorXd observation;  ///< per observation entry (observation units)
  double reward = std::numeric_limits<double>::infinity();          ///< per step
  double episode_return = std::numeric_limits<double>::infinity();  ///< per episode
  double q = std::numeric_limits<double>::infinity();               ///< per vine branch
  double action_sigmas = 10.0;            ///< Gaussian actions: standard deviations from the mean
  double distribution_tolerance = 1e-6;   ///< |d - d_policy| <= tol (1 + |d_policy|)
};

/// Checks `batch` (already of the right shapes: fromMsg, checkShape) against `bounds`
/// and against `policy`, the policy of the version it claims.
/// @throws std::invalid_argument naming the field, the entry, the value and the bound.
void screenExperience(const ExperienceBatch& batch, const StochasticPolicy& policy,
                      const ExperienceBounds& bounds);

}  // namespace trpo_ros
