#pragma once
/// @file command_mapping.h
/// The one mapping between a control (what Environment::stepControl takes) and a
/// command (an entry of the `command` topic, command_units.h), per actuator a:
///   command_a = offset_a + scale_a x clamp(control_a, low_a, high_a)
///   control_a = (command_a - offset_a) / scale_a             (the inverse, unclamped)
/// with, by kind:
///  - effort:     offset 0, scale the actuator's gear (N or N m per unit of ctrl), the
///                control clamped to the actuator's control range (MuJoCo ctrlrange);
///  - position:   offset the PD default position, scale PdGains.scale (m or rad per unit
///                of action), the action clamped to [-1, 1]: the command is the PD's
///                target q* (JointGroupPositionController's contract);
///  - normalized: offset 0, scale 1 (the control itself), clamped to the control range.
/// The simulator turns commands into controls, the controller controls into commands,
/// the environment actions into PD targets, all through this (commandMapping builds the
/// mapping of an environment's model in given units).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/sim/task.h"

struct mjModel_;

namespace trpo_ros {

class Environment;

/// Units of the `command` topic (command_units.h): kEffort, N or N m (gear x control; a
/// position-mode task: position targets, m or rad); kNormalized, the control itself.
enum class CommandUnits { kEffort, kNormalized };

/// "effort" or "normalized". @throws std::invalid_argument naming the accepted values.
CommandUnits parseCommandUnits(const std::string& units);

struct CommandMapping {
  Eigen::VectorXd offset;  ///< command units
  Eigen::VectorXd scale;   ///< command units per control unit, never 0
  Eigen::VectorXd low;     ///< control range (control units)
  Eigen::VectorXd high;

  Eigen::Index size() const { return offset.size(); }
  /// The command of actuator `a` for `control`.
  double command(Eigen::Index a, double control) const;
  /// *command (resized) for `control` (size()). @throws std::invalid_argument on a size mismatch.
  void toCommand(const Eigen::Ref<const Eigen::VectorXd>& control, Eigen::VectorXd* command) const;
  /// *control (resized): the control whose command is `command` (size()), unclamped.
  /// @throws std::invalid_argument on a size mismatch.
  void toControl(const Eigen::Ref<const Eigen::VectorXd>& command, Eigen::VectorXd* control) const;
};

/// Position targets of the PD actuators `pd` (one per actuator), the action in [-1, 1].
/// @throws std::invalid_argument if a scale is 0 or not finite.
CommandMapping positionMapping(const std::vector<PdGains>& pd);

/// Per actuator, the command per unit of control: gear x gain for kEffort (the
/// Environment's actuatorGear), 1 for kNormalized.
/// @throws std::invalid_argument for kEffort if an actuator's gear is 0 or not finite (no
/// effort could be turned back into a control).
Eigen::VectorXd commandScale(const mjModel_* model, CommandUnits units);

/// How `environment`'s controls and the commands in `units` map: position targets for a
/// position-mode task in effort units, else the gears (kEffort, commandScale) or 1
/// (kNormalized), clamped to the control range.
/// @throws std::invalid_argument as commandScale.
CommandMapping commandMapping(const Environment& environment, CommandUnits units);

}  // namespace trpo_ros
