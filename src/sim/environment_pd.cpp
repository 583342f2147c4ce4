// How a command acts on the Environment's actuators: as the actuator controls (effort
// mode), or as the targets of the PD law that position mode runs through the actuators
// every MuJoCo step: tau = kp (q* - q) - kd qdot, control = tau / gear, clamped to the
// actuator's control range (kp and kd scaled by the episode's draws).
#include <mujoco/mujoco.h>

#include <algorithm>

#include "trpo_ros/sim/environment.h"

namespace trpo_ros {

void Environment::applyCommand(const Eigen::Ref<const Eigen::VectorXd>& command) {
  if (task_.action_mode == ActionMode::kPosition) {
    for (int a = 0; a < model_->nu; ++a) targets_[a] = position_targets_.command(a, command[a]);
  } else {
    for (int a = 0; a < model_->nu; ++a) data_->ctrl[a] = command[a];
  }
}

void Environment::applyPd() {
  for (int a = 0; a < model_->nu; ++a) {
    const PdGains& gains = task_.pd[static_cast<std::size_t>(a)];
    const double q = data_->qpos[pd_qpos_[static_cast<std::size_t>(a)]];
    const double qd = data_->qvel[pd_dof_[static_cast<std::size_t>(a)]];
    const double kp = randomization_.empty() ? gains.stiffness : gains.stiffness * randomization_.stiffnessScale(a);
    const double kd = randomization_.empty() ? gains.damping : gains.damping * randomization_.dampingScale(a);
    const double tau = kp * (targets_[a] - q) - kd * qd;
    data_->ctrl[a] = std::clamp(tau / pd_gear_[static_cast<std::size_t>(a)], actuator_low_[a], actuator_high_[a]);
  }
}

}  // namespace trpo_ros
