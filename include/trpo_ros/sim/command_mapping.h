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
/// the environment actions into PD targets, all through this (commandMapping in
/// command_units.h builds the effort and normalized kinds from a model).

#include <vector>

#include <Eigen/Core>

#include "trpo_ros/sim/task.h"

namespace trpo_ros {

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

}  // namespace trpo_ros
