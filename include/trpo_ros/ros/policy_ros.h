#pragma once
/// @file policy_ros.h
/// PolicyRos (`policy_node`, default name /controller): a trained policy as a
/// controller. It reads `joint_states` (sensor_msgs/JointState; joints matched by name,
/// in any order) and publishes `command` (std_msgs/Float64MultiArray, one effort per
/// actuator in the task's actuator order: the contract of ros_control's
/// JointGroupEffortController) from the policy's mean action, clamped to the policy's
/// control range: by default in N or N m (gear x control), or the control itself with
/// ~command_units normalized; the layout names the actuators (command_units.h).
/// A task in position mode (task.h PdGains) commands instead, by default, joint-position
/// targets q* = default + scale x clamp(action, -1, 1) (m or rad, one per actuator's
/// joint in actuator order, the layout naming the joints): the contract of ros_control's
/// JointGroupPositionController, the robot's own PD doing the rest; with ~command_units
/// normalized, the action itself. The watchdog's "zero effort" is then action 0: the
/// default pose.
///
/// Policy: the file `~policy` if given, and every valid trpo_ros/PolicyParams on the
/// `policy` topic (the learner's latched /policy) replaces the running one. A file that
/// cannot be used (missing, corrupted, truncated, not fitting its task) stops the node
/// at start: the constructor throws and policy_node exits with status 1 and the file's
/// problem. A malformed message is rejected with an error naming the problem; the node
/// keeps the policy it has (or, given no file, waits for one) and keeps serving.
///
/// Control rate: 1/dt of the policy's task (dt = frame skip x MuJoCo timestep), or
/// `~control_rate`. A command answers the first joint state stamped at or after the
/// next control instant (period dt, with half a period of tolerance for jitter), so a
/// faster joint-state stream is decimated to the control rate and the command follows
/// its joint state without waiting for a timer. A state stamped at the instant of the
/// last command is answered again: it is the same state offered again (simulator_node
/// re-publishes its first state until a command reaches it, and the first answer may be
/// lost to a connection not made yet). Stamps and ages are in ROS time (simulated time
/// under /use_sim_time).
///
/// Bad input, each rejected with a throttled error (no command from it): an unknown
/// joint (not one the policy reads, unless `~ignore_extra_joints`), a missing joint,
/// position/velocity arrays not matching the names, a non-finite position or velocity.
/// Watchdog: while no good joint state arrived for `~watchdog_timeout` seconds (or none
/// yet), zero effort is commanded at the control rate.
///
/// Floating base: a policy whose observation reads base quantities (height, orientation,
/// base-frame velocities) also subscribes `~odometry_topic` (default `odom`,
/// nav_msgs/Odometry) and, with `~base_orientation_source imu`, `~imu_topic` (default
/// `imu`, sensor_msgs/Imu) for the orientation and angular velocity; which field feeds
/// which quantity is in base_state.h (the values are used as the Environment computes
/// them, so a simulated state gives the simulated observation). A joint state is answered
/// once each base message it needs is stamped no more than `~base_state_max_lag` (default
/// half a control period) before it: either may arrive first. A base message with a
/// non-finite field or a non-unit quaternion is rejected with a throttled error naming the
/// field (the last good one is kept). A joint state waits (at most ~watchdog_timeout) for
/// its base state; while the last good base message is older (receipt) than
/// ~watchdog_timeout, a joint state that cannot be answered is refused with an error saying
/// so (before any base message: a warning that it waits), and, no state being good, the
/// watchdog commands zero effort. A task observing contact forces
/// is refused (no standard message carries them).
///
/// Threads: with `~inline_joint_states` (default) each joint state is handled in the
/// thread that delivers it (roscpp's network thread for a TCP publisher; in a nodelet
/// manager, the publishing driver's own thread, zero-copy), not queued for the spinner:
/// the queue costs a thread wake-up per state, which is most of the latency tail on a
/// loaded machine (`./trpo bench controller` measures both). Policy messages, the
/// watchdog timer and diagnostics run on the node's callback queue; a mutex serialises
/// them with the joint-state handler. Commands are published as shared pointers, so a
/// subscriber in the same process (a nodelet) receives the message object itself.
///
/// Diagnostics (diagnostic_updater, on /diagnostics every ~diagnostic_period s, default
/// 1): status "controller: controller" (the node or nodelet name, without its leading slash,
/// then the task) with the keys policy version, task, target rate
/// (Hz), achieved rate (Hz: commands answering joint states per second since the last
/// report), watchdog (ok / waiting for joint states / tripped), base state (not observed /
/// ok / why it cannot be used: missing or older than watchdog_timeout), seconds since good joint
/// state, joint states received, rejected joint states, rejected base states (Odometry,
/// Imu), commands published, zero-effort
/// commands, non-finite actions, rejected policies, last rejection. Level: ERROR without
/// a policy or once the watchdog tripped after joint states had arrived (zero effort),
/// WARN while waiting for a first joint state, OK while controlling.

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/callback_queue_interface.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <trpo_ros/PolicyParams.h>

#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/ros/base_state.h"
#include "trpo_ros/ros/command_units.h"
#include "trpo_ros/ros/control_conversions.h"
#include "trpo_ros/sim/observation_history.h"
#include "trpo_ros/sim/task.h"

namespace trpo_ros {

/// Parameters of the policy node, read once at start (private namespace).
struct PolicyNodeSettings {
  std::string policy;              ///< ~policy: policy file to run; empty: wait for `policy`
  std::string task_file;           ///< ~task_file: the policy's task file (else its task name resolves)
  std::string task_directory;      ///< ~task_directory: folder of <task>.yaml (default: the built-in tasks)
  /// ~command_units: "effort" (N, N m: gear x control) or "normalized" (the control).
  std::string command_units = "effort";
  double control_rate = 0.0;       ///< ~control_rate (Hz): 0 = 1/dt of the policy's task
  double watchdog_timeout = 0.5;   ///< ~watchdog_timeout (s): joint states older: zero effort
  bool ignore_extra_joints = false;  ///< ~ignore_extra_joints: accept joints the policy ignores
  /// ~realtime_priority: 0 = normal scheduling; 1..99 = SCHED_FIFO at this priority for
  /// every thread of the node (needs CAP_SYS_NICE; a failure is logged, not fatal), so
  /// joint-state handling is not queued behind other work on a loaded machine.
  int realtime_priority = 0;
  /// ~inline_joint_states: handle a joint state in the thread that delivers it (no
  /// queue, no thread wake-up); false: queue it for the node's spinner.
  bool inline_joint_states = true;
  double diagnostic_period = 1.0;  ///< ~diagnostic_period (wall s): /diagnostics interval
  std::string odometry_topic = "odom";  ///< ~odometry_topic: base state (nav_msgs/Odometry)
  std::string imu_topic = "imu";        ///< ~imu_topic: base orientation (sensor_msgs/Imu)
  /// ~base_orientation_source: "odometry" or "imu" (orientation and angular velocity).
  std::string base_orientation_source = "odometry";
  /// ~base_state_max_lag (s): a base message may be stamped this much before the joint
  /// state it completes; 0 = half the control period.
  double base_state_max_lag = 0.0;
};

/// A callback queue that runs each callback at once in the thread that adds it. Given
/// to a subscriber, its callback runs in the thread delivering the message: roscpp's
/// network thread, or the publisher's thread for a publisher in the same process.
class InlineCallbackQueue : public ros::CallbackQueueInterface {
 public:
  void addCallback(const ros::CallbackInterfacePtr& callback, uint64_t owner_id) override;
  void removeByID(uint64_t owner_id) override {}
};

/// Sets SCHED_FIFO `priority` (1..99) on every thread of this process (threads created
/// later inherit it). @return an empty string, or what failed.
std::string setRealtimePriority(int priority);

/// The policy node (policy_node, or the trpo_ros/PolicyNodelet nodelet).
class PolicyRos {
 public:
  /// Reads the settings and loads ~policy.
  /// @throws std::invalid_argument on bad settings or a ~policy file it cannot use
  ///         ("policy file rejected: <file>: <problem>").
  PolicyRos(ros::NodeHandle node, ros::NodeHandle private_node);

  /// Replaces the running policy. @throws std::invalid_argument (naming the problem) if
  /// the contents are invalid, the task is unknown, or its model cannot be loaded; the
  /// running policy is kept then.
  void setPolicy(const PolicyFileContents& contents);

  bool hasPolicy() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<bool>(controller_);
  }
  /// Control period of the running policy (s); 0 without a policy.
  double controlPeriod() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return controller_ ? controller_->period : 0.0;
  }

 private:
  /// Everything derived from one policy.
  struct Controller {
    PolicyFileContents contents;
    Task task;
    std::unique_ptr<StochasticPolicy> policy;
    double period = 0.0;       ///< control period (s)
    Eigen::VectorXd observation;
    Eigen::VectorXd action;
    Eigen::VectorXd control;   ///< controlSize()
    CommandMapping command;    ///< control to command (command_mapping.h)
    /// The task's binding to the last joint-state layout.
    JointStateBinding joint_state_binding;
    BaseStateNeeds base_needs;  ///< base-state messages the observation reads
    /// Names of the command entries: joints (position targets) or actuators.
    std::vector<std::string> command_joints;
    /// last_action and history entries (observation_history.h): built from the joint
    /// states answered and the commands published, as the simulator builds them.
    ObservationHistory history;
  };

  /// One base-state message stream.
  struct BaseSourceStatus {
    bool have = false;    ///< a good message arrived since the policy was set
    double stamp = 0.0;   ///< its stamp (s; receipt time if unstamped)
    ros::Time received;   ///< its receipt time (ROS time)
  };

  static PolicyNodeSettings readSettings(const ros::NodeHandle& private_node);

  void onJointState(const sensor_msgs::JointState::ConstPtr& msg);
  void onPolicy(const PolicyParams::ConstPtr& msg);
  void onWatchdog(const ros::TimerEvent& event);
  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg);
  void onImu(const sensor_msgs::Imu::ConstPtr& msg);
  /// The rest with mutex_ held. answer(): observation (with base_inputs_), schedule,
  /// control, command.
  void answer(const sensor_msgs::JointState& msg);
  /// Answers pending_joint_state_ once the base messages it needs are there.
  void answerPending();
  bool readsBase() const;
  /// Empty, or why the base state cannot be used (missing, older than watchdog_timeout).
  std::string staleBaseState() const;
  void markReceived(const std_msgs::Header& header, BaseSourceStatus* source);
  void onBadBaseState(const std::string& what, const std::string& problem);
  /// Subscribes the base topics the running policy needs (once), resets their status.
  void subscribeBaseState();
  std::string baseStateSummary() const;
  static double stampOf(const std_msgs::Header& header);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);
  /// Everything derived from one policy, built without mutex_ (it reads only settings_):
  /// from the recipe of a policy file or message, no task file or model is read; else the
  /// task resolves by name or ~task_file, and its model is loaded where needed.
  /// @throws std::invalid_argument naming the problem.
  std::unique_ptr<Controller> makeController(const PolicyFileContents& contents) const;
  /// Runs `controller` from now on (mutex_ held): topics, layout, schedule, watchdog.
  void installController(std::unique_ptr<Controller> controller);

  /// controller_->control: the clamped control of the mean action at the observation.
  /// @return false if it is not finite.
  bool computeControl();
  void publishControl(const Eigen::Ref<const Eigen::VectorXd>& control);

  PolicyNodeSettings settings_;
  BaseOrientationSource orientation_source_;  ///< settings_.base_orientation_source, parsed
  std::unique_ptr<Controller> controller_;
  double next_command_ = 0.0;  ///< next control instant (s, joint-state stamp time); 0: none
  double last_command_stamp_ = -1.0;  ///< stamp (s) of the state the last command answered
  ros::Time last_good_state_;  ///< receipt time of the last accepted joint state
  bool have_good_state_ = false;
  bool stale_ = true;          ///< watchdog state, for logging transitions once
  std::string policy_error_;   ///< why there is no policy (repeated while joint states arrive)
  TaskInputs base_inputs_;     ///< the last good base state (base fields only)
  BaseSourceStatus odometry_;
  BaseSourceStatus imu_;
  /// A joint state waiting for the base state of its instant.
  sensor_msgs::JointState::ConstPtr pending_joint_state_;
  ros::Time pending_received_;  ///< its receipt time (ROS time)

  // Counters for diagnostics, since start.
  std::uint64_t joint_states_ = 0;
  std::uint64_t rejected_joint_states_ = 0;
  std::uint64_t rejected_base_states_ = 0;  ///< Odometry / Imu messages rejected
  std::uint64_t commands_ = 0;          ///< commands answering a joint state
  std::uint64_t zero_commands_ = 0;     ///< watchdog zero-effort commands
  std::uint64_t non_finite_actions_ = 0;
  std::uint64_t rejected_policies_ = 0;
  std::string last_rejection_;
  std::uint64_t reported_commands_ = 0;  ///< commands_ at the last diagnostics report
  ros::WallTime reported_at_;

  /// Guards everything above and controller_: joint states may be handled in another
  /// thread than the node's queue (~inline_joint_states).
  mutable std::mutex mutex_;
  InlineCallbackQueue inline_queue_;
  ros::NodeHandle node_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diagnostics_timer_;
  std_msgs::MultiArrayLayout command_layout_;  ///< names the running policy's actuators
  ros::Publisher command_publisher_;
  ros::Subscriber joint_state_subscriber_;
  ros::Subscriber policy_subscriber_;
  ros::Subscriber odometry_subscriber_;
  ros::Subscriber imu_subscriber_;
  ros::Timer watchdog_timer_;
};

}  // namespace trpo_ros
