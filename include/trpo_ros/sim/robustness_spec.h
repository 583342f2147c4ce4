#pragma once
/// @file robustness_spec.h
/// What a task file says about the world not being its model (config/tasks.md, keys
/// `randomization`, `observation_noise`, `action_delay`, `observation_delay`,
/// `perturbation`), as plain data that Task carries. Every draw is made by the Environment
/// from its own seeded generator (domain_randomization.h, disturbances.h) and is part of
/// its SimSnapshot; a task with none of these keys draws nothing and simulates exactly as
/// without them.

#include <string>
#include <vector>

namespace trpo_ros {

/// The largest scale of a model quantity and the longest delay that still describe a
/// robot (two orders of magnitude from the model; a second of latency): past them a value
/// is a typo, not a robot, and task files and the evaluator refuse it.
constexpr double kMaxRobotScale = 100.0;
constexpr double kMaxRobotDelaySeconds = 1.0;
/// The largest push: a velocity change of 100 m/s, a force of 1e5 N (a tonne accelerated
/// at 100 m/s^2). Past them a push is a typo, and would only make the simulation diverge.
constexpr double kMaxPushSpeed = 100.0;
constexpr double kMaxPushForce = 1.0e5;

/// What a randomisation term changes, per element, relative to the model's nominal value.
enum class RandomizedQuantity {
  kBodyMass,         ///< body_mass (and body_inertia) x draw; bodies
  kBodyAddedMass,    ///< body_mass + draw (kg), body_inertia x (m + draw) / m; bodies
  kBodyComOffset,    ///< body_ipos + draw (m), per axis x, y, z; bodies
  kGeomFriction,     ///< geom_friction sliding coefficient x draw; geoms
  kJointDamping,     ///< dof_damping x draw, every dof of the joint; joints
  kJointArmature,    ///< dof_armature x draw; joints
  kActuatorStrength, ///< actuator_gear x draw (the controller keeps the nominal gear); actuators
  kPdStiffness,      ///< position mode: PdGains::stiffness x draw; actuators
  kPdDamping,        ///< position mode: PdGains::damping x draw; actuators
};

enum class DrawDistribution {
  kUniform,     ///< U(low, high)
  kLogUniform,  ///< exp(U(log low, log high)); low > 0
};

/// One `randomization:` entry: drawn at every reset.
struct RandomizationTerm {
  RandomizedQuantity quantity = RandomizedQuantity::kBodyMass;
  /// Bodies, geoms, joints or actuators by name; empty = all (bodies but the world; geoms;
  /// joints; the task's actuators).
  std::vector<std::string> names;
  double low = 1.0;   ///< scale (dimensionless), or kg (added mass), or m (com offset)
  double high = 1.0;  ///< low <= high; low == high is a fixed perturbation
  DrawDistribution distribution = DrawDistribution::kUniform;
  /// false: one draw shared by every element (one per axis for a com offset); true: one
  /// per element (per element and axis).
  bool per_element = false;
  std::string key;  ///< "randomization[2]"

  /// True for the terms whose draw multiplies the nominal value (draws must be > 0).
  bool isScale() const {
    return quantity != RandomizedQuantity::kBodyAddedMass &&
           quantity != RandomizedQuantity::kBodyComOffset;
  }
};

/// One `observation_noise:` entry: added to the matching observation entries at every
/// observation, in the entry's units, before clipping; never to last_action.
struct ObservationNoiseTerm {
  /// Observation type it applies to (an `observation:` type name, e.g. "joint_velocity"),
  /// or empty with `index` set.
  std::string type;
  std::vector<std::string> joints;  ///< joint types: only these joints (empty: all)
  int index = -1;                   ///< a single observation entry (0-based), lag 0
  bool normal = false;              ///< false: U(-scale, scale); true: N(0, scale^2)
  double scale = 0.0;               ///< > 0, the entry's units
  std::string key;
};

/// A range of seconds [low, high] drawn uniformly per episode; enabled when set.
struct DelayRange {
  bool enabled = false;
  double low = 0.0;   ///< s, >= 0
  double high = 0.0;  ///< s, >= low
};

enum class PushKind {
  kVelocity,  ///< a velocity change of the body's subtree: force m_subtree dv / timestep for one MuJoCo step
  kForce,     ///< a force (N) held for `duration` seconds
};

/// One `perturbation:` entry: pushes on a body at random intervals. Each push draws, per
/// world axis listed, a value in [low, high] (m/s or N) and the time to the next push in
/// [interval_low, interval_high] (s); the first push comes one drawn interval after reset.
struct PushTerm {
  PushKind kind = PushKind::kVelocity;
  std::string body;
  std::vector<int> axes = {0, 1, 2};  ///< world axes 0, 1, 2 = x, y, z
  double low = 0.0;
  double high = 0.0;
  double interval_low = 1.0;   ///< s, > 0
  double interval_high = 1.0;  ///< s, >= interval_low
  double duration = 0.0;       ///< s, force pushes: held this long (at least one MuJoCo step)
  std::string key;
};

/// The task file's sim-to-real knobs. Empty: the nominal, exact simulation.
struct Robustness {
  std::vector<RandomizationTerm> randomization;
  std::vector<ObservationNoiseTerm> observation_noise;
  DelayRange action_delay;  ///< s: the command takes effect round(d / timestep) MuJoCo steps later
  /// s: the policy reads the sensors of round(d / dt) environment steps before
  DelayRange observation_delay;
  std::vector<PushTerm> perturbation;

  bool empty() const {
    return randomization.empty() && observation_noise.empty() && !action_delay.enabled &&
           !observation_delay.enabled && perturbation.empty();
  }
};

}  // namespace trpo_ros
