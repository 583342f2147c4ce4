#include "trpo_ros/sim/command_mapping.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <mujoco/mujoco.h>

#include "trpo_ros/sim/environment.h"

namespace trpo_ros {
namespace {

void checkSize(Eigen::Index size, Eigen::Index expected, const char* what) {
  if (size != expected) {
    throw std::invalid_argument(std::string("CommandMapping: ") + what + " has " +
                                std::to_string(size) + " entries, expected " +
                                std::to_string(expected));
  }
}

}  // namespace

CommandUnits parseCommandUnits(const std::string& units) {
  if (units == "effort") return CommandUnits::kEffort;
  if (units == "normalized") return CommandUnits::kNormalized;
  throw std::invalid_argument("~command_units must be 'effort' (N or N m, gear x control) or "
                              "'normalized' (the control itself), got '" + units + "'");
}

double CommandMapping::command(Eigen::Index a, double control) const {
  return offset[a] + scale[a] * std::clamp(control, low[a], high[a]);
}

void CommandMapping::toCommand(const Eigen::Ref<const Eigen::VectorXd>& control,
                               Eigen::VectorXd* command) const {
  checkSize(control.size(), size(), "the control");
  command->resize(size());
  for (Eigen::Index a = 0; a < size(); ++a) (*command)[a] = this->command(a, control[a]);
}

void CommandMapping::toControl(const Eigen::Ref<const Eigen::VectorXd>& command,
                               Eigen::VectorXd* control) const {
  checkSize(command.size(), size(), "the command");
  *control = (command - offset).cwiseQuotient(scale);
}

CommandMapping positionMapping(const std::vector<PdGains>& pd) {
  const auto n = static_cast<Eigen::Index>(pd.size());
  CommandMapping m{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd::Constant(n, -1.0),
                   Eigen::VectorXd::Constant(n, 1.0)};
  for (Eigen::Index a = 0; a < n; ++a) {
    const PdGains& gains = pd[static_cast<std::size_t>(a)];
    if (!std::isfinite(gains.scale) || gains.scale == 0.0) {
      throw std::invalid_argument("PD actuator " + std::to_string(a) + " has scale " +
                                  std::to_string(gains.scale) + ": no target range");
    }
    m.offset[a] = gains.default_position;
    m.scale[a] = gains.scale;
  }
  return m;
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

}  // namespace trpo_ros
