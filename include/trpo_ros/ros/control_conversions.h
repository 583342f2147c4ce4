#pragma once
/// @file control_conversions.h
/// The robot-facing messages, checked: effort commands (std_msgs/Float64MultiArray, the
/// contract of ros_control's JointGroupEffortController) into a control vector, and
/// joint states (sensor_msgs/JointState, joints by name in any order) into a task's
/// observation. Used by SimulatorRos and PolicyRos, and fuzzed (test/fuzz).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>

#include "trpo_ros/sim/joint_state_observation.h"
#include "trpo_ros/sim/task.h"

namespace trpo_ros {

/// One effort per actuator, in `actuators` order, every one finite; copied into
/// *command (resized).
/// @throws std::invalid_argument "N efforts, expected M (one per actuator)" or
///         "effort i (NAME) is not finite"; *command is unchanged then.
void commandFromMsg(const std_msgs::Float64MultiArray& msg,
                    const std::vector<std::string>& actuators, Eigen::VectorXd* command);

/// The observation of `task` (observationSize(), resized) from a joint state: its names,
/// positions and velocities checked and read as observeJointState
/// (sim/joint_state_observation.h) does.
/// @throws std::invalid_argument naming the problem.
void observationFromJointState(const sensor_msgs::JointState& msg, const Task& task,
                               const std::vector<std::string>& known_joints,
                               bool ignore_extra_joints, JointStateBinding* cache,
                               Eigen::VectorXd* observation);

/// Same for a floating-base task: the base quantities come from `base` (base_state.h fills
/// its base fields from Odometry / Imu).
void observationFromJointState(const sensor_msgs::JointState& msg, const Task& task,
                               const std::vector<std::string>& known_joints,
                               bool ignore_extra_joints, const TaskInputs& base,
                               JointStateBinding* cache, Eigen::VectorXd* observation);

}  // namespace trpo_ros
