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

#include <std_msgs/MultiArrayLayout.h>

#include "trpo_ros/sim/command_mapping.h"

namespace trpo_ros {

// CommandUnits, parseCommandUnits, commandScale, commandMapping: command_mapping.h.

/// The layout described in the file comment.
std_msgs::MultiArrayLayout commandLayout(const std::vector<std::string>& actuators);

}  // namespace trpo_ros
