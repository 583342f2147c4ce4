#include "trpo_ros/ros/base_state.h"

#include <cmath>
#include <stdexcept>

#include <mujoco/mujoco.h>

#include "trpo_ros/sim/base_orientation.h"

namespace trpo_ros {
namespace {

void checkFinite(double value, const std::string& field) {
  if (!std::isfinite(value)) throw std::invalid_argument(field + " is not finite");
}

void checkVector(const geometry_msgs::Vector3& v, const std::string& field) {
  checkFinite(v.x, field + ".x");
  checkFinite(v.y, field + ".y");
  checkFinite(v.z, field + ".z");
}

// (w, x, y, z), checked finite and of unit length.
Eigen::Vector4d unitQuaternion(const geometry_msgs::Quaternion& q, const std::string& field) {
  checkFinite(q.x, field + ".x");
  checkFinite(q.y, field + ".y");
  checkFinite(q.z, field + ".z");
  checkFinite(q.w, field + ".w");
  const Eigen::Vector4d quaternion(q.w, q.x, q.y, q.z);
  // An estimator's quaternions are unit to rounding; anything else is a wrong field
  // (an all-zero "no orientation" message, say), not a rotation.
  if (std::abs(quaternion.norm() - 1.0) > 0.01) {
    throw std::invalid_argument(field + " is not a unit quaternion (norm " +
                                std::to_string(quaternion.norm()) + ")");
  }
  return quaternion;
}

Eigen::Vector3d vectorOf(const geometry_msgs::Vector3& v) { return Eigen::Vector3d(v.x, v.y, v.z); }

// MuJoCo's (w, x, y, z) and 3-vectors into message fields.
void setQuaternion(const mjtNum* q, geometry_msgs::Quaternion* msg) {
  msg->w = q[0];
  msg->x = q[1];
  msg->y = q[2];
  msg->z = q[3];
}

template <typename Xyz>  // geometry_msgs::Point or Vector3
void setXyz(const mjtNum* v, Xyz* msg) {
  msg->x = v[0];
  msg->y = v[1];
  msg->z = v[2];
}

}  // namespace

void baseStateFromOdometry(const nav_msgs::Odometry& msg, bool orientation, TaskInputs* inputs) {
  checkFinite(msg.pose.pose.position.z, "nav_msgs/Odometry pose.pose.position.z");
  checkVector(msg.twist.twist.linear, "nav_msgs/Odometry twist.twist.linear");
  Eigen::Vector4d quaternion;
  if (orientation) {
    quaternion = unitQuaternion(msg.pose.pose.orientation, "nav_msgs/Odometry pose.pose.orientation");
    checkVector(msg.twist.twist.angular, "nav_msgs/Odometry twist.twist.angular");
  }
  inputs->base_height = msg.pose.pose.position.z;
  inputs->base_linear_velocity = vectorOf(msg.twist.twist.linear);
  if (orientation) {
    setBaseOrientation(quaternion, inputs);
    inputs->base_angular_velocity = vectorOf(msg.twist.twist.angular);
  }
}

void baseStateFromImu(const sensor_msgs::Imu& msg, TaskInputs* inputs) {
  const Eigen::Vector4d quaternion = unitQuaternion(msg.orientation, "sensor_msgs/Imu orientation");
  checkVector(msg.angular_velocity, "sensor_msgs/Imu angular_velocity");
  setBaseOrientation(quaternion, inputs);
  inputs->base_angular_velocity = vectorOf(msg.angular_velocity);
}

void odometryFromSimulation(const mjModel_* model, const mjData_* data, int base_joint,
                            const BaseStateFrames& frames, nav_msgs::Odometry* msg) {
  const mjtNum* position = data->qpos + model->jnt_qposadr[base_joint];
  const mjtNum* quaternion = position + 3;
  const mjtNum* velocity = data->qvel + model->jnt_dofadr[base_joint];
  mjtNum rotation[9];
  mju_quat2Mat(rotation, quaternion);
  msg->header.frame_id = frames.odometry;
  msg->child_frame_id = frames.base;
  setXyz(position, &msg->pose.pose.position);
  setQuaternion(quaternion, &msg->pose.pose.orientation);
  // A free joint's linear velocity is in the world frame, its angular velocity in the
  // body frame; Odometry's twist is in the child (base) frame. Same routine as
  // Environment::updateInputs, so the two agree to the last bit.
  mjtNum linear[3];
  mju_mulMatTVec(linear, rotation, velocity, 3, 3);
  setXyz(linear, &msg->twist.twist.linear);
  setXyz(velocity + 3, &msg->twist.twist.angular);
}

void imuFromSimulation(const mjModel_* model, const mjData_* data, int base_joint,
                       const Eigen::Vector3d& world_acceleration, const BaseStateFrames& frames,
                       sensor_msgs::Imu* msg) {
  const mjtNum* quaternion = data->qpos + model->jnt_qposadr[base_joint] + 3;
  const mjtNum* velocity = data->qvel + model->jnt_dofadr[base_joint];
  mjtNum rotation[9];
  mju_quat2Mat(rotation, quaternion);
  msg->header.frame_id = frames.base;
  setQuaternion(quaternion, &msg->orientation);
  setXyz(velocity + 3, &msg->angular_velocity);
  const Eigen::Vector3d specific =
      world_acceleration - Eigen::Vector3d(model->opt.gravity[0], model->opt.gravity[1], model->opt.gravity[2]);
  mjtNum body[3];  // the specific force in the base frame
  mju_mulMatTVec(body, rotation, specific.data(), 3, 3);
  setXyz(body, &msg->linear_acceleration);
  msg->orientation_covariance.fill(0.0);
  msg->angular_velocity_covariance.fill(0.0);
  msg->linear_acceleration_covariance.fill(0.0);
}

}  // namespace trpo_ros
