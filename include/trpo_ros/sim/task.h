#pragma once
/// @file task.h
/// Task definitions: observation, reward, termination, reset noise, frame skip and
/// episode limit, all in terms of NAMED 1-DOF joints (hinge or slide), so the same code
/// turns a simulator state or a sensor_msgs/JointState into the observation.
///
/// Tasks (config/tasks.md has the full tables):
///   cartpole, cartpole_discrete   Barto, Sutton and Anderson (1983) balance task
///   swimmer, hopper, walker2d     Gymnasium v4 definitions (Swimmer-v4, Hopper-v4,
///                                 Walker2d-v4), to compare with published numbers
///   swimmer_paper, hopper_paper,  TRPO paper, section 8.1: full state observations,
///   walker2d_paper                v_x - 1e-5 |u|^2 (+1 per non-terminal step for the
///                                 hopper and walker; walker: foot impact penalty)
///
/// Observation layouts (joint positions p(.) in m or rad, velocities v(.) in m/s or
/// rad/s; "clip" = clipped to [-10, 10]):
///   cartpole(_discrete)  4: p(cart_joint) p(pole_joint) v(cart_joint) v(pole_joint)
///   swimmer              8: p(free_body_rot motor1_rot motor2_rot),
///                           v(slider1 slider2 free_body_rot motor1_rot motor2_rot)
///   swimmer_paper       10: p and v of slider1 slider2 free_body_rot motor1_rot motor2_rot
///   hopper              11: p(rootz rooty thigh_joint leg_joint foot_joint),
///                           clip v(rootx rootz rooty thigh_joint leg_joint foot_joint)
///   hopper_paper        12: p and v of rootx rootz rooty thigh_joint leg_joint foot_joint
///   walker2d            17: p(rootz rooty thigh_joint leg_joint foot_joint thigh_left_joint
///                           leg_left_joint foot_left_joint), clip v(rootx + those 8)
///   walker2d_paper      18: p and v of rootx rootz rooty and the six leg joints
///
/// Reward of one environment step (dt = frame_skip * timestep seconds), u = the applied
/// (clamped) control, x = position of the task's forward joint:
///   r = forward_weight (x_after - x_before) / dt - control_cost_weight |u|^2
///       + alive_bonus [only if the step does not terminate, when alive_bonus_nonterminal]
///       - impact_weight sum_feet max(0, F_foot / (M g) - 1)^2
/// where F_foot (N) is the normal contact force on a foot geom, averaged over the frame
/// skip's MuJoCo steps, and M g the robot's weight (N).

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace trpo_ros {

/// Which joint quantity an observation entry or bound reads.
enum class JointQuantity { kPosition, kVelocity };

/// One observation entry: a joint's position (m or rad) or velocity (m/s or rad/s),
/// clipped to [-clip, clip].
struct ObservationEntry {
  std::string joint;
  JointQuantity quantity = JointQuantity::kPosition;
  double clip = std::numeric_limits<double>::infinity();
};

/// The episode continues ("healthy") while low < value < high for every bound.
struct HealthyBound {
  std::string joint;
  JointQuantity quantity = JointQuantity::kPosition;
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
};

/// A task's joint references resolved against one list of joint names (a model's, or a
/// JointState's): indices into that list. Made by Task::bind, used by the hot paths.
struct JointBinding {
  std::vector<int> observation;  ///< per observation entry
  std::vector<int> healthy;      ///< per healthy bound
  int forward = -1;              ///< forward joint, -1 if the task has none
};

/// Everything that defines a task. Plain data: see makeTask for the definitions.
struct Task {
  std::string name;   ///< e.g. "hopper_paper"
  std::string robot;  ///< model file urdf/<robot>.xml and urdf/<robot>.urdf
  /// Actuators in action order; the model must have exactly these, in this order.
  std::vector<std::string> actuators;
  std::vector<ObservationEntry> observation;
  std::vector<HealthyBound> healthy;  ///< empty: never terminates
  std::string forward_joint;          ///< empty: no forward reward
  double forward_weight = 0.0;        ///< per m/s of the forward joint
  double control_cost_weight = 0.0;   ///< per |u|^2 (u in control units)
  double alive_bonus = 0.0;           ///< per environment step
  bool alive_bonus_nonterminal = false;  ///< paper: bonus only for non-terminal steps
  double impact_weight = 0.0;            ///< walker2d_paper foot impact penalty weight
  std::vector<std::string> impact_geoms;  ///< foot geoms the impact penalty watches
  /// Reset: qpos = qpos0 + U(-s, s), qvel = U(-s, s) per coordinate, s = reset_noise.
  double reset_noise = 0.0;
  int frame_skip = 1;       ///< MuJoCo steps per environment step
  int episode_limit = 1000; ///< environment steps; reaching it truncates (not terminal)
  /// Discrete tasks: the control vector of each action index; empty: continuous, the
  /// action is the control vector itself.
  std::vector<Eigen::VectorXd> discrete_controls;

  bool isDiscrete() const { return !discrete_controls.empty(); }
  int numActions() const { return static_cast<int>(discrete_controls.size()); }
  int observationSize() const { return static_cast<int>(observation.size()); }
  int controlSize() const { return static_cast<int>(actuators.size()); }
  /// Floats per action: 1 (the index) for discrete tasks, else controlSize().
  int actionSize() const { return isDiscrete() ? 1 : controlSize(); }

  /// Joints the observation reads, in first-use order (what PolicyParams.joint_names and
  /// a deployed controller's JointState must provide).
  std::vector<std::string> observationJoints() const;
  /// Every joint the task reads (observation, bounds, forward joint), first-use order.
  std::vector<std::string> requiredJoints() const;

  /// Resolves the task's joints in `joint_names`.
  /// @throws std::invalid_argument naming the first required joint that is missing.
  JointBinding bind(const std::vector<std::string>& joint_names) const;

  /// Observation (observationSize(), written in place) from joint positions and
  /// velocities indexed like the names given to bind(). Allocates nothing.
  void observe(const JointBinding& binding, const Eigen::Ref<const Eigen::VectorXd>& positions,
               const Eigen::Ref<const Eigen::VectorXd>& velocities,
               Eigen::Ref<Eigen::VectorXd> observation) const;

  /// bind + observe for one sensor_msgs/JointState-like sample: names, positions and
  /// velocities in any order, extra joints ignored. The simulator runs the same code.
  /// @throws std::invalid_argument on a missing joint or a size mismatch.
  void observationFromJoints(const std::vector<std::string>& names,
                             const Eigen::Ref<const Eigen::VectorXd>& positions,
                             const Eigen::Ref<const Eigen::VectorXd>& velocities,
                             Eigen::VectorXd* observation) const;

  /// True when a healthy bound is violated (episode over, terminal). Allocates nothing.
  bool terminated(const JointBinding& binding, const Eigen::Ref<const Eigen::VectorXd>& positions,
                  const Eigen::Ref<const Eigen::VectorXd>& velocities) const;

  /// Control vector (controlSize()) of an action: the action itself for continuous
  /// tasks (not yet clamped), the table entry for discrete ones.
  /// @throws std::invalid_argument on a wrong size, a non-finite value, or a discrete
  /// action that is not an integer index in [0, numActions()).
  void controlFromAction(const Eigen::Ref<const Eigen::VectorXd>& action,
                         Eigen::Ref<Eigen::VectorXd> control) const;

  /// The reward formula of the file comment. forward_velocity in m/s, control the
  /// applied control, terminal whether the step ended the episode, impact the sum over
  /// feet of max(0, F_foot / (M g) - 1)^2 (0 for tasks without impact_geoms).
  double reward(double forward_velocity, const Eigen::Ref<const Eigen::VectorXd>& control,
                bool terminal, double impact) const;
};

/// Names of all tasks, in documentation order.
std::vector<std::string> taskNames();

/// The task of that name. @throws std::invalid_argument for an unknown name, listing
/// the known ones.
Task makeTask(const std::string& name);

}  // namespace trpo_ros
