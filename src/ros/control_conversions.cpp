#include "trpo_ros/ros/control_conversions.h"

#include <cmath>
#include <stdexcept>

namespace trpo_ros {

void commandFromMsg(const std_msgs::Float64MultiArray& msg,
                    const std::vector<std::string>& actuators, Eigen::VectorXd* command) {
  const std::size_t expected = actuators.size();
  if (msg.data.size() != expected) {
    throw std::invalid_argument(std::to_string(msg.data.size()) + " efforts, expected " +
                                std::to_string(expected) + " (one per actuator)");
  }
  for (std::size_t i = 0; i < expected; ++i) {
    if (!std::isfinite(msg.data[i])) {
      throw std::invalid_argument("effort " + std::to_string(i) + " (" + actuators[i] +
                                  ") is not finite");
    }
  }
  *command = Eigen::Map<const Eigen::VectorXd>(msg.data.data(), static_cast<Eigen::Index>(expected));
}

void observationFromJointState(const sensor_msgs::JointState& msg, const Task& task,
                               const std::vector<std::string>& known_joints,
                               bool ignore_extra_joints, JointStateBinding* cache,
                               Eigen::VectorXd* observation) {
  observationFromJointState(msg, task, known_joints, ignore_extra_joints, TaskInputs(), cache,
                            observation);
}

void observationFromJointState(const sensor_msgs::JointState& msg, const Task& task,
                               const std::vector<std::string>& known_joints,
                               bool ignore_extra_joints, const TaskInputs& base,
                               JointStateBinding* cache, Eigen::VectorXd* observation) {
  observeJointState(msg.name, msg.position, msg.velocity, task, known_joints, ignore_extra_joints,
                    base, cache, observation);
}

}  // namespace trpo_ros
