#pragma once
/// @file policy_file.h
/// The policy file: a versioned little-endian binary format holding everything needed
/// to run a trained policy (docs/policy_file.md gives the byte layout; versions 1 to 3
/// are read, 3 is written), in the fields of binary_io.h.
///
/// Writing is atomic (atomic_file.h): a crash leaves either the old file or the new
/// one. Reading checks every size against a bound before allocating, rejects NaN/Inf
/// and inconsistent sizes, and verifies the CRC-32.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/core/normalizer.h"
#include "trpo_ros/core/policy.h"

namespace trpo_ros {

/// A malformed, inconsistent, unreadable or unwritable policy file (or policy message
/// contents). The message names the file and the problem. Derives from std::invalid_argument so callers that
/// catch the core's precondition errors catch it too.
class PolicyFileError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Bounds checked before any allocation while reading.
struct PolicyFileLimits {
  static constexpr std::size_t kMaxString = 4096;        ///< bytes per string
  static constexpr std::size_t kMaxNames = 4096;         ///< joint names
  static constexpr std::size_t kMaxDimension = 1000000;  ///< observation/action/hidden size
  static constexpr std::size_t kMaxHiddenLayers = 64;
  static constexpr std::size_t kMaxParameters = 100000000;  ///< theta entries
  static constexpr std::size_t kMaxDefinition = 1u << 20;   ///< bytes of the task definition
};

/// What a controller needs besides the network to run on a robot without the simulator's
/// model (format version 2; empty, period 0, when read from a version-1 file; no
/// actuator joints from a version-2 file).
struct DeploymentRecipe {
  std::string task_definition;              ///< the task file's text (YAML, config/tasks.md)
  std::vector<std::string> actuator_names;  ///< actuators in action order
  Eigen::VectorXd actuator_gear;            ///< effort (N m or N) per unit of control, per actuator
  double control_period = 0.0;              ///< s per control step (frame skip x timestep); 0: unknown
  /// Version 3: the joint each actuator drives, in action order (position targets name
  /// them, JointGroupPositionController's contract); empty: unknown.
  std::vector<std::string> actuator_joints;
};

/// Everything a policy file holds.
struct PolicyFileContents {
  std::string task;                      ///< task name, e.g. "hopper"
  std::vector<std::string> joint_names;  ///< joints whose state makes the observation
  /// architecture.observation_clip must equal normalizer.clip (stored once).
  PolicyArchitecture architecture;
  Eigen::VectorXd theta;       ///< StochasticPolicy parameter vector (policy.h layout)
  NormalizerState normalizer;  ///< mean, std: observation_size entries
  /// Control range (actuator units). Gaussian: action_size entries each. Categorical:
  /// any equal number (the actuators the discrete actions drive), possibly none.
  Eigen::VectorXd action_low, action_high;
  std::uint32_t policy_version = 0;  ///< learner's version counter (0: initial policy)
  DeploymentRecipe recipe;           ///< version 2 (actuator joints: version 3)
};

/// Current format version written by savePolicyFile; loadPolicyFile reads it and 1.
constexpr std::uint32_t kPolicyFileVersion = 3;

/// Number of theta entries a policy of this architecture has:
/// sum_l out_l (in_l + 1) over the MLP layers, plus action_size log-stds (Gaussian).
/// @throws std::invalid_argument on a bad architecture (unknown distribution, a size
///         out of PolicyFileLimits, a categorical with fewer than 2 actions).
std::size_t policyParameterCount(const PolicyArchitecture& architecture);

/// Checks a contents struct as loadPolicyFile does (sizes within limits and mutually
/// consistent, every float finite, std and count >= 0, clip > 0, low <= high).
/// @param context prefix of the error message, e.g. the file name.
/// @throws PolicyFileError naming the problem.
void validatePolicyFileContents(const PolicyFileContents& contents, const std::string& context);

/// Encodes to the byte layout of docs/policy_file.md (after validation).
/// @throws PolicyFileError if the contents are invalid.
std::vector<std::uint8_t> encodePolicyFile(const PolicyFileContents& contents,
                                           std::uint32_t version = kPolicyFileVersion);
/// Decodes and validates; `context` (the file name) prefixes error messages.
/// @throws PolicyFileError on any problem.
PolicyFileContents decodePolicyFile(const std::vector<std::uint8_t>& bytes,
                                    const std::string& context);

/// Validates, encodes and writes atomically.
/// @throws PolicyFileError if the contents are invalid or the file cannot be written.
void savePolicyFile(const std::string& path, const PolicyFileContents& contents);
/// Reads, decodes and validates. @throws PolicyFileError naming `path` and the problem.
PolicyFileContents loadPolicyFile(const std::string& path);

/// Architecture, theta and normaliser of `policy` in a contents struct; task, joint
/// names, action bounds and version are left for the caller to fill.
PolicyFileContents policyFileContents(const StochasticPolicy& policy);
/// The policy described by `contents` (architecture, theta, normaliser).
/// @throws PolicyFileError if the contents are invalid.
StochasticPolicy makePolicy(const PolicyFileContents& contents);

}  // namespace trpo_ros
