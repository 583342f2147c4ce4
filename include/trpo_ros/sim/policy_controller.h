#pragma once
/// @file policy_controller.h
/// PolicyController: a trained policy as a controller, without ROS (ros/policy_ros.h
/// wraps it as policy_node). A joint state's contents and the base state in, a command
/// out, on the control schedule:
///
/// Built from a policy file's or a PolicyParams message's contents. A version-2 or 3
/// policy carries its task definition, gears, control period (and actuator joints), so
/// no task file or MuJoCo model is read; otherwise the task resolves by name or
/// `task_file`, and its model is loaded for what the recipe lacks.
///
/// Command (command_mapping.h): by default efforts in N or N m (gear x control, clamped to
/// the policy's control range), one per actuator; a position-mode task commands
/// joint-position targets q* = default + scale x clamp(action, -1, 1) (m or rad), one per
/// actuator's joint; with CommandUnits::kNormalized the control (position mode: the
/// action) itself.
///
/// Schedule: period 1/control_rate, or the task's dt. A joint state answers when stamped
/// at or after the next control instant, with half a period of tolerance for jitter, so a
/// faster joint-state stream is decimated to the control rate. A state stamped at the
/// instant of the last answer is answered again (the same state offered again: its
/// observation memory is not advanced). A state more than a period late, or more than two
/// periods early (the clock jumped back), restarts the schedule.
///
/// Observation: Task::observe's entries from the joint state and base state
/// (joint_state_observation.h), completed by ObservationHistory (last_action, history)
/// from the states answered and the commands given, as the Environment builds them.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/sim/base_state_sync.h"
#include "trpo_ros/sim/command_mapping.h"
#include "trpo_ros/sim/joint_state_observation.h"
#include "trpo_ros/sim/observation_history.h"
#include "trpo_ros/sim/task.h"

namespace trpo_ros {

/// How a controller is built from a policy (policy_node's parameters of the same names).
struct PolicyControllerSettings {
  std::string task_file;       ///< the policy's task file (else its task name resolves)
  std::string task_directory;  ///< folder of <task>.yaml (default: the built-in tasks)
  CommandUnits command_units = CommandUnits::kEffort;
  double control_rate = 0.0;   ///< Hz; 0 = 1/dt of the policy's task
  bool ignore_extra_joints = false;  ///< accept joints the policy does not read
  BaseOrientationSource base_orientation_source = BaseOrientationSource::kOdometry;
};

class PolicyController {
 public:
  /// What answer() did with a joint state.
  enum class Answer {
    kCommand,    ///< command() answers it
    kDecimated,  ///< between two control instants: no command
    kNonFinite,  ///< the policy's action is not finite: no command
  };

  /// @throws std::invalid_argument naming the problem: invalid contents, a task that does
  ///         not resolve or does not fit the policy, a task observing what no standard
  ///         message carries (baseStateNeeds), a gear that is 0 or not finite (effort
  ///         units), a model that cannot be loaded where one is needed, a control period
  ///         that is not a positive finite time.
  PolicyController(const PolicyFileContents& contents, const PolicyControllerSettings& settings);

  /// Answers a joint state (names, positions, velocities, observeJointState's
  /// contract) stamped `stamp` (s), the base quantities from `base`, on the schedule.
  /// @throws std::invalid_argument on a bad joint state; nothing changes then.
  Answer answer(const std::vector<std::string>& names, const std::vector<double>& positions,
                const std::vector<double>& velocities, double stamp, const TaskInputs& base);
  /// The watchdog's command: control 0 (zero effort; position mode the default pose),
  /// which is also the last action the observation sees next; the schedule restarts.
  void commandZero();

  /// The last command (command units, one per commandNames() entry).
  const Eigen::VectorXd& command() const { return command_; }
  /// Names of the command entries: the actuators' joints (position targets) or actuators.
  const std::vector<std::string>& commandNames() const { return command_names_; }
  /// The observation of the last joint state answered (completed by the history).
  const Eigen::VectorXd& observation() const { return observation_; }
  const PolicyFileContents& contents() const { return contents_; }
  const Task& task() const { return task_; }
  /// Control period (s).
  double period() const { return period_; }
  /// The base-state messages the observation reads.
  const BaseStateNeeds& baseNeeds() const { return base_needs_; }

 private:
  /// control_: the clamped control of the mean action at observation_.
  /// @return false if it is not finite.
  bool computeControl();
  void computeCommand();

  PolicyFileContents contents_;
  Task task_;
  bool ignore_extra_joints_ = false;
  std::unique_ptr<StochasticPolicy> policy_;
  double period_ = 0.0;
  BaseStateNeeds base_needs_;
  CommandMapping mapping_;
  std::vector<std::string> command_names_;
  JointStateBinding binding_;
  ObservationHistory history_;
  Eigen::VectorXd observation_;
  Eigen::VectorXd action_;
  Eigen::VectorXd control_;  ///< controlSize()
  Eigen::VectorXd command_;
  double next_command_ = 0.0;         ///< next control instant (s); 0: none
  double last_command_stamp_ = -1.0;  ///< stamp (s) of the state the last answer answered
};

}  // namespace trpo_ros
