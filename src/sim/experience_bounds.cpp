#include "trpo_ros/sim/experience_bounds.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

namespace trpo_ros {

ExperienceBounds experienceBounds(const Environment& environment, int vine_rollout_length) {
  static_assert(kMujocoMaxValue == mjMAXVAL, "MuJoCo's bound on qpos, qvel, qacc");
  const Task& task = environment.task();
  ExperienceBounds bounds;
  bounds.observation.resize(task.observationSize());
  for (int i = 0; i < task.observationSize(); ++i) {
    const double clip = task.observation[static_cast<std::size_t>(i)].clip;
    bounds.observation(i) = std::isfinite(clip) ? std::min(clip, kMujocoMaxValue) : kMujocoMaxValue;
  }
  double control_squared = 0.0;
  for (Eigen::Index j = 0; j < environment.controlLow().size(); ++j) {
    const double low = environment.controlLow()(j), high = environment.controlHigh()(j);
    control_squared += std::max(low * low, high * high);
  }
  const double velocity = 2.0 * kMujocoMaxValue / environment.dt();
  const double gravity = std::sqrt(environment.model()->opt.gravity[0] * environment.model()->opt.gravity[0] +
                                   environment.model()->opt.gravity[1] * environment.model()->opt.gravity[1] +
                                   environment.model()->opt.gravity[2] * environment.model()->opt.gravity[2]);
  double impact = 0.0;
  if (task.impact_weight != 0.0) {
    const double per_foot = gravity > 0.0 ? kMujocoMaxValue / gravity + 1.0 : kMujocoMaxValue;
    impact = std::abs(task.impact_weight) * static_cast<double>(task.impact_geoms.size()) *
             per_foot * per_foot;
  }
  bounds.reward = std::abs(task.forward_weight) * velocity +
                  std::abs(task.control_cost_weight) * control_squared +
                  std::abs(task.alive_bonus) + impact;
  bounds.episode_return = bounds.reward * std::max(1, task.episode_limit);
  bounds.q = bounds.reward * std::max(1, vine_rollout_length);
  return bounds;
}

}  // namespace trpo_ros
