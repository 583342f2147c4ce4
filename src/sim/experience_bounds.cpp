#include "trpo_ros/sim/experience_bounds.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

namespace trpo_ros {

ExperienceBounds experienceBounds(const Environment& environment, int vine_rollout_length) {
  static_assert(kMujocoMaxValue == mjMAXVAL, "MuJoCo's bound on qpos, qvel, qacc");
  const Task& task = environment.task();
  const mjModel* model = environment.model();
  const double gravity = mju_norm3(model->opt.gravity);
  // A contact force on the robot is at most M (1e10 + g): more would accelerate it beyond
  // MuJoCo's bound.
  double mass = 0.0;
  for (int b = 1; b < model->nbody; ++b) mass += model->body_mass[b];
  const double force_bound = std::max(1.0, mass) * (kMujocoMaxValue + gravity);
  ExperienceBounds bounds;
  bounds.observation.resize(task.observationSize());
  for (int i = 0; i < task.observationSize(); ++i) {
    const ObservationEntry& entry = task.observation[static_cast<std::size_t>(i)];
    const double largest =
        entry.quantity == Quantity::kContactForce ? force_bound : kMujocoMaxValue;
    bounds.observation(i) = std::isfinite(entry.clip) ? std::min(entry.clip, largest) : largest;
  }
  // The cost is taken on the applied control, data->ctrl, clamped to the actuator's
  // range; in position mode that is the PD's tau / gear, which an unlimited actuator
  // bounds only through |q|, |q'| <= 1e10: |tau| <= kp (|q0| + scale + 1e10) + kd 1e10.
  const bool position = task.action_mode == ActionMode::kPosition;
  double control_squared = 0.0;
  for (Eigen::Index j = 0; j < environment.actuatorLow().size(); ++j) {
    double low = environment.actuatorLow()(j), high = environment.actuatorHigh()(j);
    if (position) {
      const PdGains& pd = task.pd[static_cast<std::size_t>(j)];
      const double tau = pd.stiffness * (std::abs(pd.default_position) + pd.scale + kMujocoMaxValue) +
                         pd.damping * kMujocoMaxValue;
      const double largest = tau / std::abs(environment.actuatorGear()(j));
      // clamp(x, low, high) for x in [-largest, largest] lies between these two.
      const double from = std::clamp(-largest, low, high), to = std::clamp(largest, low, high);
      low = from;
      high = to;
    }
    control_squared += std::max(low * low, high * high);
  }
  const double velocity = 2.0 * kMujocoMaxValue / environment.dt();
  // The largest |weight x value| each reward term can reach in one step.
  const double per_foot = gravity > 0.0 ? kMujocoMaxValue / gravity + 1.0 : kMujocoMaxValue;
  bounds.reward = 0.0;
  for (const RewardTerm& term : task.reward_terms) {
    double value = 0.0;
    switch (term.kind) {
      case RewardKind::kForwardVelocity: value = velocity; break;
      case RewardKind::kControlCost: value = control_squared; break;
      case RewardKind::kAliveBonus: value = 1.0; break;
      case RewardKind::kContactCost: {
        const double force = std::isfinite(term.clip) ? std::min(term.clip, force_bound) : force_bound;
        value = 3.0 * static_cast<double>(term.names.size()) * force * force;
        break;
      }
      case RewardKind::kFootImpact:
        value = static_cast<double>(term.names.size()) * per_foot * per_foot;
        break;
    }
    bounds.reward += std::abs(term.weight) * value;
  }
  bounds.episode_return = bounds.reward * std::max(1, task.episode_limit);
  bounds.q = bounds.reward * std::max(1, vine_rollout_length);
  return bounds;
}

}  // namespace trpo_ros
