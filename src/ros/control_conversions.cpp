#include "trpo_ros/ros/control_conversions.h"

#include <algorithm>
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
  const std::size_t joints = msg.name.size();
  if (msg.position.size() != joints || msg.velocity.size() != joints) {
    throw std::invalid_argument(std::to_string(joints) + " joint names but " +
                                std::to_string(msg.position.size()) + " positions and " +
                                std::to_string(msg.velocity.size()) + " velocities");
  }
  // Never bound yet, an empty name list included: before the fuzzer found it, a first
  // joint state without names skipped the binding and read past an empty index list.
  if (!cache->bound || msg.name != cache->names) {
    cache->bound = false;
    if (!ignore_extra_joints) {
      for (const std::string& name : msg.name) {
        if (std::find(known_joints.begin(), known_joints.end(), name) == known_joints.end()) {
          throw std::invalid_argument("unknown joint '" + name + "' (the policy reads " +
                                      joinNames(known_joints) + ")");
        }
      }
    }
    for (const ObservationEntry& entry : task.observation) {
      if (entry.quantity == Quantity::kContactForce) {
        throw std::invalid_argument("task '" + task.name + "' observes contact forces (" +
                                    entry.key + "), which a joint state lacks");
      }
    }
    JointBinding binding = task.bind(msg.name);
    cache->binding = std::move(binding);
    cache->names = msg.name;
    cache->bound = true;
  }
  observation->resize(task.observationSize());
  TaskInputs inputs = base;
  inputs.joint_positions = msg.position.data();
  inputs.joint_velocities = msg.velocity.data();
  inputs.contact_forces = nullptr;
  inputs.observation = nullptr;
  task.observe(cache->binding, inputs, *observation);
  for (Eigen::Index i = 0; i < observation->size(); ++i) {
    if (!std::isfinite((*observation)(i))) {
      const ObservationEntry& entry = task.observation[static_cast<std::size_t>(i)];
      if (isBaseQuantity(entry.quantity)) {
        throw std::invalid_argument("base state entry " + entry.key + " is not finite");
      }
      throw std::invalid_argument(
          std::string(entry.quantity == Quantity::kJointPosition ? "position" : "velocity") +
          " of joint '" + entry.name + "' is not finite");
    }
  }
}

}  // namespace trpo_ros
