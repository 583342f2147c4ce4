#pragma once
/// @file task.h
/// A task as plain data: the model it runs, its actions, observation, reward, termination,
/// reset noise, frame skip and episode limit, all by the model's joint, body, geom and
/// actuator NAMES. Tasks are files (config/tasks/<name>.yaml, format in config/tasks.md),
/// read by loadTaskFile (task_file.h); the Environment binds the names to its model.
///
/// Observation: a list of scalar entries, each one quantity (joint position or velocity,
/// base height, a component of the base orientation, gravity direction, linear or angular
/// velocity, base tilt, or of a body's contact force, or the previous step's command),
/// clipped to [-clip, clip]; with `history: N` a file entry also holds its values of the
/// N - 1 previous environment steps (ObservationEntry::lag, filled by ObservationHistory).
///
/// Reward of one environment step (dt = frame_skip * timestep seconds): the sum, in file
/// order, of its terms, each weight x value for gains (forward_velocity, alive_bonus) and
/// - weight x value for costs (control_cost, contact_cost, foot_impact):
///   forward_velocity  (p_after - p_before) / dt of a joint's position or a body's
///                     position along a world axis (m/s or rad/s)
///   control_cost      |u|^2, u = the applied (clamped) control (control units)
///   alive_bonus       1 per step, or only per non-terminal step (nonterminal: true)
///   contact_cost      sum over named bodies of |clip(F_body)|^2 (N^2)
///   foot_impact       sum over named geoms of max(0, F_n / (M g) - 1)^2, F_n the normal
///                     contact force on the geom averaged over the frame skip's MuJoCo
///                     steps, M g the robot's weight (N) (dimensionless)

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/sim/robustness_spec.h"

namespace trpo_ros {

/// A scalar the task reads from the simulation (or, deployed, from sensors).
enum class Quantity {
  kJointPosition,         ///< named 1-DOF joint position (m or rad)
  kJointVelocity,         ///< named 1-DOF joint velocity (m/s or rad/s)
  kBaseHeight,            ///< world z of the free-joint base (m)
  kBaseQuaternion,        ///< base orientation, component 0..3 = w, x, y, z (base to world),
                          ///< canonical sign (canonicalQuaternion): q and -q read the same
  kBaseQposQuaternion,    ///< the free joint's qpos quaternion as integrated (path-dependent sign)
  kBaseGravity,           ///< unit gravity direction in the base frame, component 0..2
  kBaseLinearVelocity,    ///< base linear velocity in the base frame, component 0..2 (m/s)
  kBaseWorldLinearVelocity,  ///< base linear velocity in the world frame, component 0..2 (m/s)
  kBaseAngularVelocity,   ///< base angular velocity in the base frame, component 0..2 (rad/s)
  kBaseTilt,              ///< angle between the base z axis and world z (rad, in [0, pi])
  kContactForce,          ///< contact force on a named body, world frame, component 0..2 (N)
  kObservation,           ///< healthy bounds only: observation entry `component`
  /// The command of the previous environment step, component = actuator index, in action
  /// units (the clamped control; position mode the clamped action); 0 before the first.
  /// Task::observe writes 0: ObservationHistory (observation_history.h) fills it.
  kLastAction,
};

/// True for the quantities that need a free-joint base.
bool isBaseQuantity(Quantity quantity);

/// The task file's observation `type:` of a quantity (e.g. "joint_velocity"; every base
/// orientation form is "base_orientation"), as observation-noise terms name it.
std::string observationTypeName(Quantity quantity);

/// One observation entry, clipped to [-clip, clip].
struct ObservationEntry {
  Quantity quantity = Quantity::kJointPosition;
  std::string name;   ///< joint (joint quantities) or body (contact force); else empty
  int component = 0;  ///< vector component (base and contact quantities)
  double clip = std::numeric_limits<double>::infinity();
  std::string key;    ///< where the task file declares it, e.g. "observation[1].joints[2]"
  /// Environment steps back (0 = now): the value the entry of the same key with lag 0 had
  /// `lag` observations ago (`history:`). Task::observe writes the current value:
  /// ObservationHistory replaces it.
  int lag = 0;
};

/// The episode stays healthy while low < value < high (NaN is unhealthy).
struct HealthyBound {
  Quantity quantity = Quantity::kJointPosition;
  std::string name;
  int component = 0;
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  std::string key;
  /// Unit the file gave the range in (empty: the quantity's own); joint ranges in deg or
  /// rad need a hinge, in m a slide (checked when the model is bound).
  std::string unit;
};

enum class RewardKind { kForwardVelocity, kControlCost, kAliveBonus, kContactCost, kFootImpact };

/// One reward term (file comment for the formulas).
struct RewardTerm {
  RewardKind kind = RewardKind::kAliveBonus;
  double weight = 0.0;       ///< units in config/tasks.md (per m/s, per control^2, ...)
  std::string joint;         ///< forward_velocity of a joint
  std::string body;          ///< forward_velocity of a body (its frame origin)
  int axis = 0;              ///< forward_velocity of a body: world axis 0, 1, 2 = x, y, z
  std::vector<std::string> names;  ///< contact_cost: bodies; foot_impact: geoms
  double clip = std::numeric_limits<double>::infinity();  ///< contact_cost: per component (N)
  bool nonterminal = false;  ///< alive_bonus: only for steps that do not terminate
  std::string key;
};

enum class ActionMode {
  kEffort,    ///< action = actuator controls (efforts / gear), clamped to the control range
  kPosition,  ///< action = joint-position targets around a default pose, PD at every MuJoCo step
};

/// An actuator the task file adds to the model (URDF models have none), in action order.
struct ActuatorDeclaration {
  std::string name;
  std::string joint;
  double gear = 1.0;          ///< effort (N or N m) per unit of control
  double control_low = -1.0;  ///< control range
  double control_high = 1.0;
  std::string key;
};

/// PD gains of one actuator in position mode: target q* = default_position + scale x a (a
/// the action, clamped to [-1, 1]); effort tau = stiffness (q* - q) - damping q', applied as
/// control tau / gear (clamped to the control range) at every MuJoCo step.
struct PdGains {
  double default_position = 0.0;  ///< m or rad
  double scale = 1.0;             ///< m or rad of target per action unit
  double stiffness = 0.0;         ///< N/m or N m/rad
  double damping = 0.0;           ///< N s/m or N m s/rad
};

enum class NoiseDistribution { kUniform, kNormal };

/// Reset noise of one state vector: U(-scale, scale) or N(0, scale^2) per coordinate.
struct ResetNoise {
  NoiseDistribution distribution = NoiseDistribution::kUniform;
  double scale = 0.0;
};

/// A task's references resolved against one list of joint names (a model's 1-DOF joints,
/// or a JointState's): per observation entry and healthy bound, the index into the joint
/// arrays (joint quantities), into TaskInputs::contact_forces (3 x body slot + component),
/// or the component. Made by Task::bind, used by the hot paths.
struct JointBinding {
  std::vector<int> observation;
  std::vector<int> healthy;
};

/// What a task reads, in physical units: joint positions and velocities indexed as the
/// names given to Task::bind, the base state (free-joint tasks), contact forces (3 per
/// Task::contact_bodies entry, world frame, N) and the observation (for bounds on it).
struct TaskInputs {
  const double* joint_positions = nullptr;
  const double* joint_velocities = nullptr;
  double base_height = 0.0;
  Eigen::Vector4d base_quaternion = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);  ///< canonical sign
  Eigen::Vector4d base_qpos_quaternion = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);  ///< as in qpos
  Eigen::Vector3d base_gravity = Eigen::Vector3d(0.0, 0.0, -1.0);
  Eigen::Vector3d base_linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d base_world_linear_velocity = Eigen::Vector3d::Zero();  ///< MuJoCo's free-joint qvel[0:3]
  Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();
  double base_tilt = 0.0;
  const double* contact_forces = nullptr;
  const double* observation = nullptr;
};

/// Everything that defines a task. Plain data: loadTaskFile (task_file.h) fills it.
struct Task {
  std::string name;         ///< e.g. "hopper_paper"
  std::string source_file;  ///< the task file it was read from
  std::string source_text;  ///< the task file's text (policy files carry it, DeploymentRecipe)
  std::string model_file;   ///< MJCF or URDF, absolute or relative to the working folder
  /// Actuators in action order: the model's (MJCF) or the declared ones (URDF) by name.
  std::vector<std::string> actuators;
  /// Actuators the task file adds to the model (empty: the model has its own).
  std::vector<ActuatorDeclaration> declared_actuators;
  ActionMode action_mode = ActionMode::kEffort;
  std::vector<PdGains> pd;  ///< position mode: per actuator
  std::string base_joint;   ///< free joint of the base; empty: the model's only free joint
  std::vector<ObservationEntry> observation;
  std::vector<HealthyBound> healthy;  ///< empty: never terminates
  bool terminate_when_unhealthy = true;  ///< false: bounds only gate nonterminal alive bonuses
  std::vector<RewardTerm> reward_terms;  ///< summed in this order
  /// Bodies whose contact forces the observation reads, first-use order (TaskInputs slots).
  std::vector<std::string> contact_bodies;
  ResetNoise position_noise;  ///< added to the model's qpos0 (quaternions renormalised)
  ResetNoise velocity_noise;  ///< qvel
  int frame_skip = 1;         ///< MuJoCo steps per environment step
  int episode_limit = 1000;   ///< environment steps; reaching it truncates (not terminal)
  /// Discrete tasks: the action vector (controls, or position-mode actions) of each index;
  /// empty: continuous, the action is that vector itself.
  std::vector<Eigen::VectorXd> discrete_controls;
  /// Randomised model, observation noise, action delay and pushes (robustness_spec.h).
  Robustness robustness;

  bool isDiscrete() const { return !discrete_controls.empty(); }
  int numActions() const { return static_cast<int>(discrete_controls.size()); }
  int observationSize() const { return static_cast<int>(observation.size()); }
  int controlSize() const { return static_cast<int>(actuators.size()); }
  /// Floats per action: 1 (the index) for discrete tasks, else controlSize().
  int actionSize() const { return isDiscrete() ? 1 : controlSize(); }
  /// True when the observation and bounds read only joint positions and velocities (a
  /// sensor_msgs/JointState holds all the task needs).
  bool readsOnlyJoints() const;
  /// True when the observation holds last_action or lagged (history) entries: the
  /// environment and a deployed controller then run an ObservationHistory.
  bool hasObservationMemory() const;

  /// Joints the observation reads, in first-use order (what PolicyParams.joint_names and
  /// a deployed controller's JointState must provide).
  std::vector<std::string> observationJoints() const;
  /// Every 1-DOF joint the task reads (observation, bounds, rewards), first-use order.
  std::vector<std::string> requiredJoints() const;

  /// Resolves the task's joints in `joint_names`.
  /// @throws std::invalid_argument naming the first required joint that is missing.
  JointBinding bind(const std::vector<std::string>& joint_names) const;

  /// Observation (observationSize(), written in place). Allocates nothing.
  void observe(const JointBinding& binding, const TaskInputs& inputs,
               Eigen::Ref<Eigen::VectorXd> observation) const;
  /// Same with additive sensor noise (observationSize(), the entries' units) added to each
  /// value before it is clipped: the simulator's noisy sensor.
  void observe(const JointBinding& binding, const TaskInputs& inputs,
               const Eigen::Ref<const Eigen::VectorXd>& noise,
               Eigen::Ref<Eigen::VectorXd> observation) const;
  /// Same from joint positions and velocities alone (readsOnlyJoints() tasks).
  void observe(const JointBinding& binding, const Eigen::Ref<const Eigen::VectorXd>& positions,
               const Eigen::Ref<const Eigen::VectorXd>& velocities,
               Eigen::Ref<Eigen::VectorXd> observation) const;

  /// bind + observe for one sensor_msgs/JointState-like sample: names, positions and
  /// velocities in any order, extra joints ignored. The simulator runs the same code.
  /// @throws std::invalid_argument on a missing joint, a size mismatch, or a task that
  /// reads more than joints.
  void observationFromJoints(const std::vector<std::string>& names,
                             const Eigen::Ref<const Eigen::VectorXd>& positions,
                             const Eigen::Ref<const Eigen::VectorXd>& velocities,
                             Eigen::VectorXd* observation) const;

  /// True when a healthy bound is violated. Allocates nothing.
  bool unhealthy(const JointBinding& binding, const TaskInputs& inputs) const;
  /// True when the step ends the episode: unhealthy and terminate_when_unhealthy.
  bool terminated(const JointBinding& binding, const TaskInputs& inputs) const {
    return terminate_when_unhealthy && unhealthy(binding, inputs);
  }

  /// Control vector (controlSize()) of an action: the action itself for continuous
  /// tasks (not yet clamped), the table entry for discrete ones.
  /// @throws std::invalid_argument on a wrong size, a non-finite value, or a discrete
  /// action that is not an integer index in [0, numActions()).
  void controlFromAction(const Eigen::Ref<const Eigen::VectorXd>& action,
                         Eigen::Ref<Eigen::VectorXd> control) const;

  /// The reward of the file comment from each term's value (reward_terms.size() entries, in
  /// term order; alive_bonus entries are ignored) and whether the step is healthy-ended:
  /// `ended` is true when the step's state violates a bound (nonterminal alive bonuses
  /// are then not paid).
  double reward(const double* term_values, bool ended) const;
};

/// The sign of a unit quaternion (w, x, y, z) that makes its first non-zero component
/// positive: q and -q are one rotation, and a robot's estimator may report either, so an
/// observation reads this one. Exact (a negation).
inline Eigen::Vector4d canonicalQuaternion(const Eigen::Vector4d& q) {
  for (int i = 0; i < 4; ++i) {
    if (q[i] != 0.0) return q[i] < 0.0 ? Eigen::Vector4d(-q) : q;
  }
  return q;
}

/// "a, b, c": names joined for error messages ("" when there are none).
std::string joinNames(const std::vector<std::string>& names);

/// Folder of the built-in task files (config/tasks of the source tree this was built from).
std::string defaultTaskDirectory();

/// Names of the tasks in a folder (<name>.yaml files), sorted.
std::vector<std::string> taskNames(const std::string& task_directory = defaultTaskDirectory());

/// The task file path of a name: <task_directory>/<name>.yaml.
/// @throws std::invalid_argument for a name with no such file, listing the known ones.
std::string taskFileOf(const std::string& name,
                       const std::string& task_directory = defaultTaskDirectory());

/// The task of that name, read from its file (loadTaskFile).
/// @throws std::invalid_argument for an unknown name or a bad file.
Task makeTask(const std::string& name, const std::string& task_directory = defaultTaskDirectory());

}  // namespace trpo_ros
