#include "trpo_ros/ros/command_units.h"

#include <cmath>
#include <stdexcept>

#include <mujoco/mujoco.h>

namespace trpo_ros {

CommandUnits parseCommandUnits(const std::string& units) {
  if (units == "effort") return CommandUnits::kEffort;
  if (units == "normalized") return CommandUnits::kNormalized;
  throw std::invalid_argument("~command_units must be 'effort' (N or N m, gear x control) or "
                              "'normalized' (the control itself), got '" + units + "'");
}

Eigen::VectorXd commandScale(const mjModel_* model, CommandUnits units) {
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(model->nu);
  if (units == CommandUnits::kNormalized) return scale;
  for (int a = 0; a < model->nu; ++a) {
    // A joint effort actuator's force is gear[0] x gain x ctrl (a <motor>'s gain is 1;
    // the Environment refuses any other kind); the other five gear entries serve other
    // transmissions.
    const double gear = model->actuator_gear[6 * a] * model->actuator_gainprm[mjNGAIN * a];
    if (!std::isfinite(gear) || gear == 0.0) {
      const char* name = mj_id2name(model, mjOBJ_ACTUATOR, a);
      throw std::invalid_argument(std::string("actuator '") + (name ? name : "?") +
                                  "' has gear " + std::to_string(gear) +
                                  ": efforts cannot be converted; use ~command_units normalized");
    }
    scale[a] = gear;
  }
  return scale;
}

CommandMapping commandMapping(const Environment& environment, CommandUnits units) {
  if (environment.task().action_mode == ActionMode::kPosition && units == CommandUnits::kEffort) {
    return positionMapping(environment.task().pd);
  }
  const Eigen::VectorXd scale = commandScale(environment.model(), units);
  return CommandMapping{Eigen::VectorXd::Zero(scale.size()), scale, environment.controlLow(),
                        environment.controlHigh()};
}

std_msgs::MultiArrayLayout commandLayout(const std::vector<std::string>& actuators) {
  std_msgs::MultiArrayLayout layout;
  layout.dim.resize(1);
  for (std::size_t i = 0; i < actuators.size(); ++i) {
    layout.dim[0].label += (i ? "," : "") + actuators[i];
  }
  layout.dim[0].size = static_cast<std::uint32_t>(actuators.size());
  layout.dim[0].stride = static_cast<std::uint32_t>(actuators.size());
  return layout;
}

}  // namespace trpo_ros
