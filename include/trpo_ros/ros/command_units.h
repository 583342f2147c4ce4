#pragma once
/// @file command_units.h
/// Units of the `command` topic (std_msgs/Float64MultiArray, one entry per actuator in
/// the task's actuator order), shared by simulator_node and policy_node.
///
///  - effort (default): physical units, N for a slide joint's actuator and N m for a
///    hinge's: effort = gear x control, where control is the policy's action in the
///    actuator's control range (MuJoCo's ctrl) and gear the actuator's gear ratio. This
///    is what ros_control's JointGroupEffortController applies, so a policy node fed a
///    real robot's joint states drives the robot with the torques it was trained with.
///  - normalized: the control itself (MuJoCo ctrl units, [-1, 1] for the built-in
///    robots), for users who scale commands themselves.
/// The layout names the actuators: one dimension of size n (stride n) whose label is the
/// actuator names joined by commas, e.g. "thigh_motor,leg_motor,foot_motor".

#include <string>
#include <vector>

#include <Eigen/Core>
#include <std_msgs/MultiArrayLayout.h>

#include "trpo_ros/sim/command_mapping.h"
#include "trpo_ros/sim/environment.h"

struct mjModel_;

namespace trpo_ros {

enum class CommandUnits { kEffort, kNormalized };

/// "effort" or "normalized". @throws std::invalid_argument naming the accepted values.
CommandUnits parseCommandUnits(const std::string& units);

/// Per actuator, the command per unit of control: gear x gain for kEffort (the
/// Environment's actuatorGear), 1 for kNormalized.
/// @throws std::invalid_argument for kEffort if an actuator's gear is 0 or not finite (no
/// effort could be turned back into a control).
Eigen::VectorXd commandScale(const mjModel_* model, CommandUnits units);

/// How `environment`'s controls and the commands in `units` map (command_mapping.h):
/// position targets for a position-mode task in effort units, else the gears
/// (kEffort, commandScale) or 1 (kNormalized), clamped to the control range.
/// @throws std::invalid_argument as commandScale.
CommandMapping commandMapping(const Environment& environment, CommandUnits units);

/// The layout described in the file comment.
std_msgs::MultiArrayLayout commandLayout(const std::vector<std::string>& actuators);

}  // namespace trpo_ros
