#include "trpo_ros/ros/policy_conversions.h"

#include <string>

namespace trpo_ros {
namespace {

constexpr const char* kContext = "PolicyParams message";

/// Message dimensions are uint32; bound them before converting to the core's int.
int checkedDimension(std::uint32_t value, const char* field) {
  if (value > PolicyFileLimits::kMaxDimension) {
    throw PolicyFileError(std::string(kContext) + ": " + field + " is " + std::to_string(value) +
                          ", at most " + std::to_string(PolicyFileLimits::kMaxDimension) +
                          " allowed");
  }
  return static_cast<int>(value);
}

Eigen::VectorXd toVector(const std::vector<double>& values) {
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

std::vector<double> toStd(const Eigen::VectorXd& values) {
  return std::vector<double>(values.data(), values.data() + values.size());
}

}  // namespace

PolicyParams toMsg(const PolicyFileContents& contents) {
  validatePolicyFileContents(contents, "policy contents");
  const PolicyArchitecture& a = contents.architecture;
  PolicyParams msg;
  msg.version = contents.policy_version;
  msg.task = contents.task;
  msg.distribution = a.distribution;
  msg.observation_size = static_cast<std::uint32_t>(a.observation_size);
  msg.action_size = static_cast<std::uint32_t>(a.action_size);
  msg.hidden_sizes.assign(a.hidden_sizes.begin(), a.hidden_sizes.end());
  msg.initial_log_std = a.initial_log_std;
  msg.output_scale = a.output_scale;
  msg.theta = toStd(contents.theta);
  msg.obs_mean = toStd(contents.normalizer.mean);
  msg.obs_std = toStd(contents.normalizer.std);
  msg.obs_count = contents.normalizer.count;
  msg.obs_clip = contents.normalizer.clip;
  msg.action_low = toStd(contents.action_low);
  msg.action_high = toStd(contents.action_high);
  msg.joint_names = contents.joint_names;
  msg.task_definition = contents.recipe.task_definition;
  msg.actuator_names = contents.recipe.actuator_names;
  msg.actuator_gear = toStd(contents.recipe.actuator_gear);
  msg.control_period = contents.recipe.control_period;
  msg.actuator_joints = contents.recipe.actuator_joints;
  return msg;
}

PolicyFileContents fromMsg(const PolicyParams& msg) {
  if (msg.hidden_sizes.size() > PolicyFileLimits::kMaxHiddenLayers) {
    throw PolicyFileError(std::string(kContext) + ": " + std::to_string(msg.hidden_sizes.size()) +
                          " hidden layers, at most " +
                          std::to_string(PolicyFileLimits::kMaxHiddenLayers) + " allowed");
  }
  PolicyFileContents contents;
  contents.policy_version = msg.version;
  contents.task = msg.task;
  contents.joint_names = msg.joint_names;
  PolicyArchitecture& a = contents.architecture;
  a.distribution = msg.distribution;
  a.observation_size = checkedDimension(msg.observation_size, "observation_size");
  a.action_size = checkedDimension(msg.action_size, "action_size");
  a.hidden_sizes.clear();
  for (std::uint32_t size : msg.hidden_sizes) {
    a.hidden_sizes.push_back(checkedDimension(size, "hidden_sizes entry"));
  }
  a.initial_log_std = msg.initial_log_std;
  a.output_scale = msg.output_scale;
  a.observation_clip = msg.obs_clip;
  contents.theta = toVector(msg.theta);
  contents.normalizer.mean = toVector(msg.obs_mean);
  contents.normalizer.std = toVector(msg.obs_std);
  contents.normalizer.count = msg.obs_count;
  contents.normalizer.clip = msg.obs_clip;
  contents.action_low = toVector(msg.action_low);
  contents.action_high = toVector(msg.action_high);
  contents.recipe.task_definition = msg.task_definition;
  contents.recipe.actuator_names = msg.actuator_names;
  contents.recipe.actuator_gear = toVector(msg.actuator_gear);
  contents.recipe.control_period = msg.control_period;
  contents.recipe.actuator_joints = msg.actuator_joints;
  validatePolicyFileContents(contents, kContext);
  return contents;
}

}  // namespace trpo_ros
