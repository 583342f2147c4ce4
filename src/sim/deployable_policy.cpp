#include "trpo_ros/sim/deployable_policy.h"

namespace trpo_ros {

PolicyFileContents deployablePolicy(const Environment& environment,
                                    const StochasticPolicy& policy,
                                    std::uint32_t policy_version) {
  const Task& task = environment.task();
  PolicyFileContents contents = policyFileContents(policy);
  contents.task = task.name;
  contents.joint_names = task.observationJoints();
  contents.action_low = environment.controlLow();
  contents.action_high = environment.controlHigh();
  contents.policy_version = policy_version;
  contents.recipe.task_definition = task.source_text;
  contents.recipe.actuator_names = task.actuators;
  contents.recipe.actuator_gear = environment.actuatorGear();
  contents.recipe.control_period = environment.dt();
  contents.recipe.actuator_joints = environment.actuatorJoints();
  return contents;
}

}  // namespace trpo_ros
