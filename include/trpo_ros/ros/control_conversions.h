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

#include "trpo_ros/sim/task.h"

namespace trpo_ros {

/// One effort per actuator, in `actuators` order, every one finite; copied into
/// *command (resized).
/// @throws std::invalid_argument "N efforts, expected M (one per actuator)" or
///         "effort i (NAME) is not finite"; *command is unchanged then.
void commandFromMsg(const std_msgs::Float64MultiArray& msg,
                    const std::vector<std::string>& actuators, Eigen::VectorXd* command);

/// A task's binding to the joint names of the last joint state (rebound when they change).
struct JointStateBinding {
  bool bound = false;  ///< names and binding are set (an empty name list is a layout too)
  std::vector<std::string> names;
  JointBinding binding;
};

/// The observation of `task` (observationSize(), resized) from a joint state: as many
/// positions and velocities as names, no joint outside `known_joints` unless
/// `ignore_extra_joints`, every joint the task observes present, every observed value
/// finite. `cache` keeps the binding while the names repeat.
/// @throws std::invalid_argument naming the problem.
void observationFromJointState(const sensor_msgs::JointState& msg, const Task& task,
                               const std::vector<std::string>& known_joints,
                               bool ignore_extra_joints, JointStateBinding* cache,
                               Eigen::VectorXd* observation);

/// Same for a floating-base task: the base quantities come from `base` (its joint and
/// contact pointers are ignored; base_state.h fills the base fields from Odometry / Imu).
void observationFromJointState(const sensor_msgs::JointState& msg, const Task& task,
                               const std::vector<std::string>& known_joints,
                               bool ignore_extra_joints, const TaskInputs& base,
                               JointStateBinding* cache, Eigen::VectorXd* observation);

}  // namespace trpo_ros
