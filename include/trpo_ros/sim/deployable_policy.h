#pragma once
/// @file deployable_policy.h
/// The policy file of a policy trained on a task: what the learner writes as
/// policy.trpo and `trpo_experiment --save-policy` writes, for policy_node to deploy.

#include <cstdint>

#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/sim/environment.h"

namespace trpo_ros {

/// policyFileContents(policy) with what a controller needs from the task of
/// `environment`: its name, observation joints, control range and deployment recipe
/// (task file text, actuators, gear, control period, actuator joints).
PolicyFileContents deployablePolicy(const Environment& environment,
                                    const StochasticPolicy& policy,
                                    std::uint32_t policy_version);

}  // namespace trpo_ros
