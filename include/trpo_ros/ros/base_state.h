#pragma once
/// @file base_state.h
/// The floating base's state in standard messages, both ways: the simulator publishes
/// nav_msgs/Odometry and sensor_msgs/Imu for a free-joint base as a robot's state
/// estimator would, and a deployed controller reads them back into a task's base
/// quantities (TaskInputs), computed as Environment::updateInputs computes them.
///
/// Which message carries what (the controller's ~base_orientation_source picks the
/// source of the orientation and angular velocity):
///   base_height            Odometry pose.pose.position.z (m, in the odometry frame, whose
///                          z = 0 is the ground the task was trained on)
///   base_orientation       Odometry pose.pose.orientation, or Imu orientation: base to
///                          odometry frame (w, x, y, z), in the canonical sign
///                          (canonicalQuaternion, as the Environment): q and -q read the same
///   base_orientation gravity form, base_tilt: from that quaternion R:
///                          gravity = R^T (0, 0, -1), tilt = acos(R_zz)
///   base_linear_velocity   Odometry twist.twist.linear (m/s, in the child frame: the
///                          base, as REP 105 / nav_msgs/Odometry define it)
///   base_angular_velocity  Odometry twist.twist.angular, or Imu angular_velocity
///                          (rad/s, base frame)
/// Contact forces have no standard message: a task observing them is not deployable.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>

#include "trpo_ros/sim/base_state_sync.h"
#include "trpo_ros/sim/task.h"

struct mjModel_;
struct mjData_;

namespace trpo_ros {

// BaseOrientationSource, BaseStateNeeds, baseStateNeeds: sim/base_state_sync.h.

/// Reads height and linear velocity, and (with `orientation`) the orientation and angular
/// velocity, of an Odometry message into *inputs.
/// @throws std::invalid_argument naming the field that is not finite, or an orientation
/// that is not a unit quaternion (|q| off 1 by more than 0.01); *inputs is unchanged then.
void baseStateFromOdometry(const nav_msgs::Odometry& msg, bool orientation, TaskInputs* inputs);

/// Reads the orientation and angular velocity of an Imu message into *inputs.
/// @throws std::invalid_argument as baseStateFromOdometry; *inputs is unchanged then.
void baseStateFromImu(const sensor_msgs::Imu& msg, TaskInputs* inputs);

/// Frames of the simulator's base-state messages.
struct BaseStateFrames {
  std::string odometry = "odom";  ///< header.frame_id of Odometry (the world)
  std::string base;               ///< Odometry child_frame_id and Imu frame_id
};

/// Odometry of the free joint `base_joint` of (model, data): pose in the world
/// (odometry) frame, twist in the base frame. The stamp is left to the caller.
void odometryFromSimulation(const mjModel_* model, const mjData_* data, int base_joint,
                            const BaseStateFrames& frames, nav_msgs::Odometry* msg);

/// Imu of the same base: orientation, angular velocity (base frame) and linear
/// acceleration: the specific force R^T (a - g) in the base frame (m/s^2; at rest
/// (0, 0, 9.81) for an upright base), a = `world_acceleration` (m/s^2, world frame, of
/// the base frame's origin). Covariances are zero (unknown).
void imuFromSimulation(const mjModel_* model, const mjData_* data, int base_joint,
                       const Eigen::Vector3d& world_acceleration, const BaseStateFrames& frames,
                       sensor_msgs::Imu* msg);

}  // namespace trpo_ros
