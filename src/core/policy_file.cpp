#include "trpo_ros/core/policy_file.h"

#include <array>
#include <cmath>
#include <utility>

#include "trpo_ros/core/atomic_file.h"
#include "trpo_ros/core/binary_io.h"

namespace trpo_ros {
namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {'T', 'R', 'P', 'O', 'P', 'O', 'L', 'Y'};
// Largest file the limits allow: theta dominates (8 bytes per entry); the rest is
// bounded by strings, names and dimensions, far below the 64 MiB margin.
constexpr std::size_t kMaxFileBytes = PolicyFileLimits::kMaxParameters * 8 + (64u << 20);

[[noreturn]] void fail(const std::string& context, const std::string& problem) {
  throw PolicyFileError(context + ": " + problem);
}

void checkFinite(const Eigen::Ref<const Eigen::VectorXd>& values, const std::string& context,
                 const char* what) {
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values(i))) {
      fail(context, std::string(what) + "[" + std::to_string(i) + "] is not finite (" +
                        std::to_string(values(i)) + ")");
    }
  }
}

void checkFinite(double value, const std::string& context, const char* what) {
  if (!std::isfinite(value)) {
    fail(context, std::string(what) + " is not finite (" + std::to_string(value) + ")");
  }
}

void checkDimension(long long value, long long minimum, const std::string& context,
                    const std::string& what) {
  if (value < minimum || value > static_cast<long long>(PolicyFileLimits::kMaxDimension)) {
    fail(context, what + " is " + std::to_string(value) + ", must be in [" +
                      std::to_string(minimum) + ", " +
                      std::to_string(PolicyFileLimits::kMaxDimension) + "]");
  }
}

void checkSizeEquals(Eigen::Index actual, long long expected, const std::string& context,
                     const std::string& what) {
  if (actual != expected) {
    fail(context, what + " has " + std::to_string(actual) + " entries, expected " +
                      std::to_string(expected));
  }
}

/// The architecture checks, shared by policyParameterCount and the validation.
std::size_t parameterCount(const PolicyArchitecture& a, const std::string& context) {
  const bool gaussian = a.distribution == "gaussian";
  if (!gaussian && a.distribution != "categorical") {
    fail(context, "unknown distribution '" + a.distribution +
                      "' (expected \"gaussian\" or \"categorical\")");
  }
  checkDimension(a.observation_size, 1, context, "observation_size");
  checkDimension(a.action_size, gaussian ? 1 : 2, context, "action_size");
  if (a.hidden_sizes.size() > PolicyFileLimits::kMaxHiddenLayers) {
    fail(context, std::to_string(a.hidden_sizes.size()) + " hidden layers, at most " +
                      std::to_string(PolicyFileLimits::kMaxHiddenLayers) + " allowed");
  }
  // Every factor is <= 1e6 and there are <= 65 layers: long long cannot overflow.
  long long count = 0;
  long long in = a.observation_size;
  for (std::size_t l = 0; l < a.hidden_sizes.size(); ++l) {
    checkDimension(a.hidden_sizes[l], 1, context, "hidden_sizes[" + std::to_string(l) + "]");
    count += static_cast<long long>(a.hidden_sizes[l]) * (in + 1);
    in = a.hidden_sizes[l];
  }
  count += static_cast<long long>(a.action_size) * (in + 1);
  if (gaussian) count += a.action_size;
  if (count > static_cast<long long>(PolicyFileLimits::kMaxParameters)) {
    fail(context, "the architecture has " + std::to_string(count) + " parameters, at most " +
                      std::to_string(PolicyFileLimits::kMaxParameters) + " allowed");
  }
  return static_cast<std::size_t>(count);
}

void checkString(const std::string& s, const std::string& context, const std::string& what) {
  if (s.size() > PolicyFileLimits::kMaxString) {
    fail(context, what + " is " + std::to_string(s.size()) + " bytes long, at most " +
                      std::to_string(PolicyFileLimits::kMaxString) + " allowed");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------
// Policy file

std::size_t policyParameterCount(const PolicyArchitecture& architecture) {
  return parameterCount(architecture, "PolicyArchitecture");
}

void validatePolicyFileContents(const PolicyFileContents& c, const std::string& context) {
  checkString(c.task, context, "task name");
  if (c.joint_names.size() > PolicyFileLimits::kMaxNames) {
    fail(context, std::to_string(c.joint_names.size()) + " joint names, at most " +
                      std::to_string(PolicyFileLimits::kMaxNames) + " allowed");
  }
  for (std::size_t i = 0; i < c.joint_names.size(); ++i) {
    checkString(c.joint_names[i], context, "joint name " + std::to_string(i));
  }
  const PolicyArchitecture& a = c.architecture;
  checkString(a.distribution, context, "distribution name");
  const std::size_t parameters = parameterCount(a, context);
  checkFinite(a.initial_log_std, context, "initial_log_std");
  checkFinite(a.output_scale, context, "output_scale");

  checkSizeEquals(c.theta.size(), static_cast<long long>(parameters), context,
                  "theta (for this architecture)");
  checkFinite(c.theta, context, "theta");

  const NormalizerState& n = c.normalizer;
  checkSizeEquals(n.mean.size(), a.observation_size, context,
                  "normalizer mean (observation_size)");
  checkSizeEquals(n.std.size(), a.observation_size, context, "normalizer std (observation_size)");
  checkFinite(n.mean, context, "normalizer mean");
  checkFinite(n.std, context, "normalizer std");
  for (Eigen::Index i = 0; i < n.std.size(); ++i) {
    if (n.std(i) < 0.0) fail(context, "normalizer std[" + std::to_string(i) + "] is negative");
  }
  checkFinite(n.count, context, "normalizer count");
  if (n.count < 0.0) fail(context, "normalizer count is negative");
  checkFinite(n.clip, context, "normalizer clip");
  if (!(n.clip > 0.0)) fail(context, "normalizer clip must be positive, got " + std::to_string(n.clip));
  if (a.observation_clip != n.clip) {
    fail(context, "architecture observation_clip " + std::to_string(a.observation_clip) +
                      " differs from normalizer clip " + std::to_string(n.clip));
  }

  checkSizeEquals(c.action_high.size(), c.action_low.size(), context,
                  "action_high (as action_low)");
  if (a.distribution == "gaussian") {
    checkSizeEquals(c.action_low.size(), a.action_size, context, "action_low (action_size)");
  } else {
    checkDimension(c.action_low.size(), 0, context, "number of action bounds");
  }
  const DeploymentRecipe& d = c.recipe;
  if (d.task_definition.size() > PolicyFileLimits::kMaxDefinition) {
    fail(context, "task definition is " + std::to_string(d.task_definition.size()) +
                      " bytes long, at most " + std::to_string(PolicyFileLimits::kMaxDefinition) +
                      " allowed");
  }
  if (d.actuator_names.size() > PolicyFileLimits::kMaxNames) {
    fail(context, std::to_string(d.actuator_names.size()) + " actuator names, at most " +
                      std::to_string(PolicyFileLimits::kMaxNames) + " allowed");
  }
  for (std::size_t i = 0; i < d.actuator_names.size(); ++i) {
    checkString(d.actuator_names[i], context, "actuator name " + std::to_string(i));
  }
  checkSizeEquals(d.actuator_gear.size(), static_cast<long long>(d.actuator_names.size()), context,
                  "actuator gear (one per actuator name)");
  checkFinite(d.actuator_gear, context, "actuator gear");
  checkFinite(d.control_period, context, "control period");
  if (!d.actuator_joints.empty()) {
    checkSizeEquals(static_cast<long long>(d.actuator_joints.size()),
                    static_cast<long long>(d.actuator_names.size()), context,
                    "actuator joints (one per actuator name, or none)");
  }
  for (std::size_t i = 0; i < d.actuator_joints.size(); ++i) {
    checkString(d.actuator_joints[i], context, "actuator joint " + std::to_string(i));
  }
  if (d.control_period < 0.0) fail(context, "control period is negative");
  checkFinite(c.action_low, context, "action_low");
  checkFinite(c.action_high, context, "action_high");
  for (Eigen::Index i = 0; i < c.action_low.size(); ++i) {
    if (c.action_low(i) > c.action_high(i)) {
      fail(context, "action_low[" + std::to_string(i) + "] = " + std::to_string(c.action_low(i)) +
                        " exceeds action_high[" + std::to_string(i) + "] = " +
                        std::to_string(c.action_high(i)));
    }
  }
}

std::vector<std::uint8_t> encodePolicyFile(const PolicyFileContents& c, std::uint32_t version) {
  validatePolicyFileContents(c, "policy file contents");
  if (version < 1 || version > 3) {
    fail("policy file contents", "cannot write format version " + std::to_string(version));
  }
  BinaryWriter w;
  w.raw(kMagic.data(), kMagic.size());
  w.u32(version);
  w.u32(c.policy_version);
  w.string(c.task);
  w.u32(static_cast<std::uint32_t>(c.joint_names.size()));
  for (const std::string& name : c.joint_names) w.string(name);
  const PolicyArchitecture& a = c.architecture;
  w.string(a.distribution);
  w.u32(static_cast<std::uint32_t>(a.observation_size));
  w.u32(static_cast<std::uint32_t>(a.action_size));
  w.u32(static_cast<std::uint32_t>(a.hidden_sizes.size()));
  for (int h : a.hidden_sizes) w.u32(static_cast<std::uint32_t>(h));
  w.f64(a.initial_log_std);
  w.f64(a.output_scale);
  w.f64Array(c.theta);
  w.f64Array(c.normalizer.mean);
  w.f64Array(c.normalizer.std);
  w.f64(c.normalizer.count);
  w.f64(c.normalizer.clip);
  w.f64Array(c.action_low);
  w.f64Array(c.action_high);
  if (version >= 2) {
    const DeploymentRecipe& d = c.recipe;
    w.string(d.task_definition);
    w.u32(static_cast<std::uint32_t>(d.actuator_names.size()));
    for (const std::string& name : d.actuator_names) w.string(name);
    w.f64Array(d.actuator_gear);
    w.f64(d.control_period);
  }
  if (version >= 3) {
    w.u32(static_cast<std::uint32_t>(c.recipe.actuator_joints.size()));
    for (const std::string& name : c.recipe.actuator_joints) w.string(name);
  }
  w.crc();
  return w.bytes();
}

namespace {

PolicyFileContents decodeFields(const std::vector<std::uint8_t>& bytes,
                                const std::string& context) {
  BinaryReader r(bytes, context);
  std::array<std::uint8_t, 8> magic{};
  r.raw("magic", magic.data(), magic.size());
  if (magic != kMagic) fail(context, "not a trpo_ros policy file (wrong magic bytes)");
  const std::uint32_t version = r.u32("format version");
  if (version < 1 || version > 3) {
    fail(context, "unsupported format version " + std::to_string(version) +
                      " (this build reads versions 1 to 3)");
  }
  PolicyFileContents c;
  c.policy_version = r.u32("policy version");
  c.task = r.string("task name", PolicyFileLimits::kMaxString);
  const std::uint32_t names = r.u32("joint name count");
  if (names > PolicyFileLimits::kMaxNames) {
    fail(context, std::to_string(names) + " joint names, at most " +
                      std::to_string(PolicyFileLimits::kMaxNames) + " allowed");
  }
  c.joint_names.reserve(names);
  for (std::uint32_t i = 0; i < names; ++i) {
    c.joint_names.push_back(r.string("joint name", PolicyFileLimits::kMaxString));
  }
  PolicyArchitecture& a = c.architecture;
  a.distribution = r.string("distribution name", PolicyFileLimits::kMaxString);
  const std::uint32_t observation_size = r.u32("observation size");
  const std::uint32_t action_size = r.u32("action size");
  checkDimension(observation_size, 1, context, "observation_size");
  checkDimension(action_size, 1, context, "action_size");
  a.observation_size = static_cast<int>(observation_size);
  a.action_size = static_cast<int>(action_size);
  const std::uint32_t layers = r.u32("hidden layer count");
  if (layers > PolicyFileLimits::kMaxHiddenLayers) {
    fail(context, std::to_string(layers) + " hidden layers, at most " +
                      std::to_string(PolicyFileLimits::kMaxHiddenLayers) + " allowed");
  }
  for (std::uint32_t l = 0; l < layers; ++l) {
    const std::uint32_t h = r.u32("hidden size");
    checkDimension(h, 1, context, "hidden_sizes[" + std::to_string(l) + "]");
    a.hidden_sizes.push_back(static_cast<int>(h));
  }
  a.initial_log_std = r.f64("initial log-std");
  a.output_scale = r.f64("output scale");
  c.theta = r.f64Array("theta", PolicyFileLimits::kMaxParameters);
  c.normalizer.mean = r.f64Array("normalizer mean", PolicyFileLimits::kMaxDimension);
  c.normalizer.std = r.f64Array("normalizer std", PolicyFileLimits::kMaxDimension);
  c.normalizer.count = r.f64("normalizer count");
  c.normalizer.clip = r.f64("normalizer clip");
  a.observation_clip = c.normalizer.clip;
  c.action_low = r.f64Array("action_low", PolicyFileLimits::kMaxDimension);
  c.action_high = r.f64Array("action_high", PolicyFileLimits::kMaxDimension);
  if (version >= 2) {
    DeploymentRecipe& d = c.recipe;
    d.task_definition = r.string("task definition", PolicyFileLimits::kMaxDefinition);
    const std::uint32_t actuators = r.u32("actuator count");
    if (actuators > PolicyFileLimits::kMaxNames) {
      fail(context, std::to_string(actuators) + " actuator names, at most " +
                        std::to_string(PolicyFileLimits::kMaxNames) + " allowed");
    }
    for (std::uint32_t i = 0; i < actuators; ++i) {
      d.actuator_names.push_back(r.string("actuator name", PolicyFileLimits::kMaxString));
    }
    d.actuator_gear = r.f64Array("actuator gear", PolicyFileLimits::kMaxNames);
    d.control_period = r.f64("control period");
  }
  if (version >= 3) {
    const std::uint32_t joints = r.u32("actuator joint count");
    if (joints > PolicyFileLimits::kMaxNames) {
      fail(context, std::to_string(joints) + " actuator joints, at most " +
                        std::to_string(PolicyFileLimits::kMaxNames) + " allowed");
    }
    for (std::uint32_t i = 0; i < joints; ++i) {
      c.recipe.actuator_joints.push_back(r.string("actuator joint", PolicyFileLimits::kMaxString));
    }
  }
  r.checkCrc();
  r.expectEnd();
  validatePolicyFileContents(c, context);
  return c;
}

}  // namespace

PolicyFileContents decodePolicyFile(const std::vector<std::uint8_t>& bytes,
                                    const std::string& context) {
  try {
    return decodeFields(bytes, context);
  } catch (const BinaryFormatError& e) {
    throw PolicyFileError(e.what());
  }
}

void savePolicyFile(const std::string& path, const PolicyFileContents& contents) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = encodePolicyFile(contents);
  } catch (const PolicyFileError& e) {
    throw PolicyFileError(path + ": not saved: " + e.what());
  }
  try {
    writeFileAtomically(path, bytes);
  } catch (const FileError& e) {
    throw PolicyFileError(e.what());
  }
}

PolicyFileContents loadPolicyFile(const std::string& path) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = readFileBytes(path, kMaxFileBytes);
  } catch (const FileError& e) {
    throw PolicyFileError(e.what());
  }
  return decodePolicyFile(bytes, path);
}

PolicyFileContents policyFileContents(const StochasticPolicy& policy) {
  PolicyFileContents c;
  c.architecture = policy.architecture();
  c.theta = policy.theta();
  c.normalizer = policy.normalizer().state();
  c.architecture.observation_clip = c.normalizer.clip;
  return c;
}

StochasticPolicy makePolicy(const PolicyFileContents& contents) {
  validatePolicyFileContents(contents, "policy file contents");
  StochasticPolicy policy(contents.architecture);
  policy.setTheta(contents.theta);
  policy.normalizer().setState(contents.normalizer);
  return policy;
}

}  // namespace trpo_ros
