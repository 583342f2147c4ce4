#pragma once
/// @file policy_conversions.h
/// trpo_ros/PolicyParams (the /policy message) <-> PolicyFileContents (policy_file.h).
/// The two carry the same fields, the deployment recipe included, so file -> message ->
/// file is exact (bit-identical theta, normaliser, bounds and recipe).

#include <trpo_ros/PolicyParams.h>

#include "trpo_ros/core/policy_file.h"

namespace trpo_ros {

/// The message form of a policy (for publishing on /policy).
/// @throws std::invalid_argument (PolicyFileError) naming the field if `contents` is
///         invalid (validatePolicyFileContents).
PolicyParams toMsg(const PolicyFileContents& contents);

/// A policy received as a message, checked exactly as a loaded policy file is: sizes
/// within PolicyFileLimits and consistent with the architecture, every number finite,
/// std >= 0, clip > 0, low <= high.
/// @throws std::invalid_argument (PolicyFileError) whose message names the field.
PolicyFileContents fromMsg(const PolicyParams& msg);

}  // namespace trpo_ros
