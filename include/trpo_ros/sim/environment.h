#pragma once
/// @file environment.h
/// A task's MuJoCo simulation: model loading with clear errors, reset with noise,
/// step with clamping and frame skip, observation, reward, termination and truncation,
/// and exact snapshot/restore of the state.

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/sim/command_mapping.h"
#include "trpo_ros/sim/disturbances.h"
#include "trpo_ros/sim/domain_randomization.h"
#include "trpo_ros/sim/observation_history.h"
#include "trpo_ros/sim/random.h"
#include "trpo_ros/sim/sim_state.h"
#include "trpo_ros/sim/task.h"
#include "trpo_ros/sim/task_file.h"

struct mjModel_;
struct mjData_;

namespace trpo_ros {

/// A model file that is missing, malformed, or does not fit its task. The message
/// names the file and the problem.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Which task to simulate: a task file, a task name resolved in a folder of them, or a
/// Task in memory.
struct EnvironmentSettings {
  std::string task = "cartpole";  ///< task name: <task_directory>/<task>.yaml
  std::string task_file;          ///< explicit task file; overrides task and task_directory
  std::string task_directory;     ///< folder of <name>.yaml; empty: defaultTaskDirectory()
  std::uint64_t seed = 0;         ///< reset-noise generator seed
  std::uint64_t stream = 0;       ///< reset-noise stream, e.g. the worker id
  /// A task in memory (e.g. a file's task with one randomisation term fixed, low == high):
  /// used instead of task / task_file when set. Its names are bound as a file's are.
  std::optional<Task> task_definition;
  /// Nominal evaluation: the task's randomization, observation_noise, action_delay and
  /// perturbation are off (the model as loaded, exact sensors, commands acting at once, no
  /// pushes); the observation keeps its last_action and history entries.
  bool nominal = false;
};

/// Outcome of one environment step.
struct StepResult {
  double reward = 0.0;
  bool terminated = false;  ///< a healthy bound was violated: terminal, value 0 after it
  bool truncated = false;   ///< episode limit reached without termination: bootstrap
  /// The simulation blew up: MuJoCo found a NaN, an infinity or a value past 1e10 in qpos,
  /// qvel or qacc and reset its data to the model's initial state. The step is then
  /// terminated with reward 0 (what was simulated is no robot's motion), and the state is
  /// not a continuation of the episode's.
  bool diverged = false;
  bool done() const { return terminated || truncated; }
};

/// One MuJoCo model + data running one task. Not thread-safe; one per thread. Joints of
/// any type: hinge and slide joints are the named 1-DOF joints a sensor_msgs/JointState
/// carries (jointNames(), addressed through jnt_qposadr / jnt_dofadr); a free joint is the
/// floating base whose height, orientation and velocities the task may read; ball joints
/// are simulated (their quaternions renormalised on reset) but not observable by name.
///
/// step() and reset() allocate nothing; snapshot() allocates nothing once the target's
/// vectors have the right sizes.
class Environment {
 public:
  /// Loads the task file and its model, adds the actuators the task declares, and binds
  /// every name. @throws std::invalid_argument for an unknown task; TaskFileError for a bad
  /// task file or a name the model lacks (the message names the file, the key and the
  /// model's valid names); ModelError for a missing or malformed model (with MuJoCo's
  /// message).
  explicit Environment(const EnvironmentSettings& settings);
  ~Environment();
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;

  const Task& task() const { return task_; }
  const std::string& modelFile() const { return task_.model_file; }

  /// New episode: qpos = qpos0 + noise, qvel = noise (task().position_noise and
  /// velocity_noise, free and ball quaternions renormalised), time 0, controls 0, episode
  /// step 0, drawn from the environment's generator. A task with sim-to-real terms first
  /// draws its model (randomization), then the reset noise, the action delay, the push
  /// schedule, the observation delay and the first observation's noise, in that order; a
  /// task without draws nothing more.
  void reset();
  /// Re-seeds the reset-noise generator (the next reset() uses it).
  void seed(std::uint64_t seed, std::uint64_t stream = 0) { rng_.seed(seed, stream); }

  /// One environment step with a policy action (actionSize(): controls, or the index
  /// of a discrete task), applied for frame_skip MuJoCo steps. @throws
  /// std::invalid_argument on a bad action.
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action);
  /// Same with a command vector (controlSize(), e.g. a JointGroupEffortController
  /// command), clamped to [controlLow(), controlHigh()]: effort mode, actuator controls
  /// (effort = gear x control); position mode, actions in [-1, 1] that set the PD targets
  /// q* = default + scale x action. @throws std::invalid_argument on a wrong size or a
  /// non-finite entry.
  StepResult stepControl(const Eigen::Ref<const Eigen::VectorXd>& control);

  /// Observation of the current state (observationSize()) as the policy sees it: computed by
  /// Task::observe with the sensor noise of observation_noise, completed by the
  /// ObservationHistory (last_action, history).
  const Eigen::VectorXd& observation() const { return observation_; }
  /// True when the current state ends the episode (a violated bound that terminates).
  bool isTerminal() const;

  int observationSize() const { return task_.observationSize(); }
  int actionSize() const { return task_.actionSize(); }
  int controlSize() const { return task_.controlSize(); }
  bool isDiscrete() const { return task_.isDiscrete(); }
  int numActions() const { return task_.numActions(); }

  /// Environment steps since the last reset.
  int episodeStep() const { return episode_step_; }
  /// Steps that diverged (StepResult::diverged) since construction: a diagnostic, not state.
  std::int64_t divergences() const { return divergences_; }
  /// Seconds per environment step: frame_skip * timestep.
  double dt() const { return dt_; }
  /// Simulated seconds since the last reset.
  double time() const;

  /// The model's 1-DOF (hinge and slide) joints, in model order.
  const std::vector<std::string>& jointNames() const { return joint_names_; }
  /// Current positions (m, rad) and velocities (m/s, rad/s) of jointNames().
  const Eigen::VectorXd& jointPositions() const { return joint_positions_; }
  const Eigen::VectorXd& jointVelocities() const { return joint_velocities_; }
  /// qvel / qfrc index (jnt_dofadr) of each of jointNames().
  const std::vector<int>& jointDofs() const { return joint_dofs_; }
  /// Everything the task reads of the current state (joints, base, contact forces).
  const TaskInputs& inputs() const { return inputs_; }
  /// The free joint of the floating base (its model id), or -1 when the task reads no
  /// base quantity and names no base_joint (inputs() then holds no base state).
  int baseJoint() const { return base_joint_; }
  /// Actuators in control order (= task().actuators).
  const std::vector<std::string>& actuatorNames() const { return task_.actuators; }
  /// Bounds of the command vector: the control range per actuator in effort mode (always
  /// finite: an unlimited actuator is refused there); [-1, 1] in position mode.
  const Eigen::VectorXd& controlLow() const { return control_low_; }
  const Eigen::VectorXd& controlHigh() const { return control_high_; }
  /// The actuators' own control ranges (+-infinity where a position-mode actuator has
  /// none): what the applied control, data->ctrl, is clamped to in either mode.
  const Eigen::VectorXd& actuatorLow() const { return actuator_low_; }
  const Eigen::VectorXd& actuatorHigh() const { return actuator_high_; }
  /// Effort (N m or N) per unit of actuator control, per actuator (MuJoCo's gear x gain).
  const Eigen::VectorXd& actuatorGear() const { return actuator_gear_; }
  /// The joint each actuator drives, in actuator order.
  const std::vector<std::string>& actuatorJoints() const { return actuator_joints_; }
  /// The actuator controls last applied (clamped), controlSize().
  Eigen::Map<const Eigen::VectorXd> control() const;
  /// Position mode: the PD targets in effect (m or rad, actuator order).
  const Eigen::VectorXd& positionTargets() const { return targets_; }
  /// The observation without sensor noise and memory (what `type: observation` healthy
  /// bounds read); equal to observation() for a task with neither.
  const Eigen::VectorXd& noiselessObservation() const { return robust_ ? clean_observation_ : observation_; }
  /// This episode's model draws (DomainRandomization, SimSnapshot::randomization order).
  const std::vector<double>& randomizationDraws() const { return randomization_.draws(); }
  /// This episode's action delay, in MuJoCo steps (0 without action_delay).
  int actionDelaySteps() const { return delay_.delaySteps(); }
  /// This episode's observation delay, in environment steps (0 without observation_delay).
  int observationDelaySteps() const { return observation_delay_.delaySteps(); }

  /// Snapshot of everything that determines the future (sim_state.h).
  SimSnapshot snapshot() const;
  /// Same into an existing state, reusing its vectors' storage.
  void snapshot(SimSnapshot* state) const;
  /// Restores a snapshot. @throws std::invalid_argument, naming the field, if the task
  /// differs, a size does not fit the model, an entry is not finite, a free or ball
  /// joint's quaternion is not of norm 1 (within kQuaternionNormTolerance), the
  /// generator state is invalid, or episode_step exceeds the episode limit; for a task with
  /// sim-to-real terms or observation memory, if a draw is impossible (a scale <= 0, a
  /// mass <= 0), the observation, queued commands, pushes or history do not fit the task
  /// (and for one without, if any of those fields is set). Nothing is changed when it
  /// throws. The state is kept as saved, to the last bit.
  void restore(const SimSnapshot& state);
  static constexpr double kQuaternionNormTolerance = 1e-3;

  /// Recomputes the bodies' world poses (mjData xpos, xquat, xmat), which mj_step leaves
  /// one substep old, for the current state, without changing the state.
  void updateBodyPoses();

  /// The MuJoCo model and data, for stepping or rendering outside the task (e.g. the
  /// raw-stepping benchmark, TF publishing). Changing the data bypasses the task.
  const mjModel_* model() const { return model_; }
  mjData_* data() { return data_; }
  const mjData_* data() const { return data_; }

 private:
  /// Binds the task's names to the model (environment_binding.cpp).
  /// @throws TaskFileError or ModelError naming what does not fit.
  void bindModel();
  void updateInputs();
  void updateObservation();
  /// Before a step: the positions the forward_velocity terms start from.
  void startRewardTerms();
  /// After a step: each term's value (term_values_) and the reward, from the step's mean
  /// |u|^2 `control_cost`, its mean foot `impact` and whether it ended unhealthy.
  double rewardOfStep(double control_cost, double impact, bool unhealthy);
  /// Sum over impact geoms of max(0, F / (M g) - 1)^2 at the current contacts.
  double impactNow() const;
  /// Contact forces (world frame, N) on each of `count` bodies into out (3 per body).
  void contactForces(const int* bodies, std::size_t count, double* out) const;
  /// Position mode: actuator controls of the PD law at the current state.
  void applyPd();
  /// Puts a clamped command in effect: the controls (effort mode) or the PD targets.
  void applyCommand(const Eigen::Ref<const Eigen::VectorXd>& command);
  /// Before MuJoCo step `now` of the episode: delayed commands due, pushes.
  void disturb(std::int64_t now);
  /// Runs a MuJoCo stage (mj_forward, mj_kinematics) for its derived quantities only:
  /// MuJoCo normalises the quaternions of qpos and mocap_quat in place, which would make
  /// a restored state differ in the last bit from the same state reached by stepping.
  void runKeepingQuaternions(void (*stage)(const mjModel_*, mjData_*));

  Task task_;
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
  std::vector<std::string> joint_names_;  ///< 1-DOF joints
  std::vector<int> joint_qpos_;           ///< their qpos addresses
  std::vector<int> joint_dofs_;           ///< their dof addresses
  std::vector<int> quaternion_qpos_;      ///< qpos address of each free or ball quaternion
  int base_joint_ = -1;                   ///< free joint of the base: model id
  int base_qpos_ = -1;                    ///< free joint of the base: qpos / dof address
  int base_dof_ = -1;
  Eigen::VectorXd joint_positions_;
  Eigen::VectorXd joint_velocities_;
  std::vector<int> contact_body_ids_;     ///< per task().contact_bodies
  std::vector<double> contact_forces_;
  TaskInputs inputs_;
  JointBinding binding_;
  /// Per reward term: the joint qpos address or body id it reads, its body ids (contact
  /// cost) or geom ids (foot impact), and scratch for its value.
  std::vector<int> term_source_;
  std::vector<std::vector<int>> term_ids_;
  std::vector<double> term_values_;
  std::vector<double> term_before_;
  bool watches_impacts_ = false;
  /// A forward_velocity term reads a body position: poses are made current after each step.
  bool reads_body_positions_ = false;
  std::vector<double> quaternion_scratch_;  ///< 4 per quaternion_qpos_ entry and per mocap body
  double weight_ = 0.0;  ///< total robot mass times gravity (N)
  /// Position mode: per actuator its joint's qpos and dof address, gear, and the targets.
  std::vector<int> pd_qpos_;
  std::vector<int> pd_dof_;
  std::vector<double> pd_gear_;
  CommandMapping position_targets_;  ///< q* = default + scale x clamp(action, -1, 1)
  Eigen::VectorXd targets_;
  Eigen::VectorXd actuator_gear_;
  std::vector<std::string> actuator_joints_;
  Eigen::VectorXd actuator_low_;   ///< actuator control range
  Eigen::VectorXd actuator_high_;
  Eigen::VectorXd control_low_;    ///< command bounds (see controlLow())
  Eigen::VectorXd control_high_;
  Eigen::VectorXd action_control_;  ///< scratch: command of the action being stepped
  Eigen::VectorXd observation_;
  Eigen::VectorXd noise_;           ///< scratch: normal reset noise, max(nq, nv)
  /// Sim-to-real terms and observation memory (robustness_spec.h); all empty for a task
  /// without them, which then runs the code paths and draws of a task before them.
  DomainRandomization randomization_;
  ObservationNoise sensor_noise_;
  CommandDelay delay_;
  ObservationDelay observation_delay_;
  PushSchedule pushes_;
  ObservationHistory history_;
  bool robust_ = false;
  Eigen::VectorXd clean_observation_;  ///< without noise and memory (bounds read it)
  Eigen::VectorXd noise_sample_;       ///< scratch: this observation's sensor noise
  Eigen::VectorXd command_;            ///< scratch: the clamped command of a step
  Eigen::VectorXd due_command_;        ///< scratch: a delayed command taking effect
  Rng rng_;
  int episode_step_ = 0;
  std::int64_t divergences_ = 0;
  double dt_ = 0.0;
};

}  // namespace trpo_ros
