#pragma once
/// @file joint_state_observation.h
/// A task's observation from a joint state's contents (names, positions, velocities:
/// joints by name in any order) and, for a floating base, the base quantities: what a
/// deployed controller observes (sim/policy_controller.h; the sensor_msgs/JointState
/// overloads are in ros/control_conversions.h).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/sim/task.h"

namespace trpo_ros {

/// A task's binding to the joint names of the last joint state (rebound when they change).
struct JointStateBinding {
  bool bound = false;  ///< names and binding are set (an empty name list is a layout too)
  std::vector<std::string> names;
  JointBinding binding;
};

/// The observation of `task` (observationSize(), resized) from a joint state: as many
/// positions (m, rad) and velocities (m/s, rad/s) as names, no joint outside
/// `known_joints` unless `ignore_extra_joints`, every joint the task observes present,
/// every observed value finite. The base quantities come from `base` (its joint and
/// contact pointers are ignored). `cache` keeps the binding while the names repeat.
/// Task::observe's output only: last_action and lagged entries are ObservationHistory's.
/// @throws std::invalid_argument naming the problem.
void observeJointState(const std::vector<std::string>& names,
                       const std::vector<double>& positions,
                       const std::vector<double>& velocities, const Task& task,
                       const std::vector<std::string>& known_joints,
                       bool ignore_extra_joints, const TaskInputs& base,
                       JointStateBinding* cache, Eigen::VectorXd* observation);

}  // namespace trpo_ros
