#pragma once
/// @file policy_ros.h
/// PolicyRos (`policy_node`, default name /controller): PolicyController
/// (sim/policy_controller.h: the policy, its command mapping, schedule and observation)
/// on ROS. It reads `joint_states` (sensor_msgs/JointState; joints matched by name, in
/// any order) and publishes `command` (std_msgs/Float64MultiArray): efforts, one per
/// actuator in the task's actuator order (ros_control's JointGroupEffortController), or
/// for a position-mode task joint-position targets, one per actuator's joint
/// (JointGroupPositionController); the layout names them (command_units.h). With
/// `~command_units normalized` it publishes the control (position mode: the action)
/// itself. A command
/// answers the joint state it was computed from, at the control rate; stamps and ages are
/// in ROS time (simulated time under /use_sim_time).
///
/// Policy: the file `~policy` if given, and every valid trpo_ros/PolicyParams on the
/// `policy` topic (the learner's latched /policy) replaces the running one. A file that
/// cannot be used (missing, corrupted, truncated, not fitting its task) stops the node
/// at start: the constructor throws and policy_node exits with status 1 and the file's
/// problem. A malformed message is rejected with an error naming the problem; the node
/// keeps the policy it has (or, given no file, waits for one) and keeps serving.
///
/// Bad input, each rejected with a throttled error (no command from it): an unknown
/// joint (not one the policy reads, unless `~ignore_extra_joints`), a missing joint,
/// position/velocity arrays not matching the names, a non-finite position or velocity.
/// Watchdog: while no good joint state arrived for `~watchdog_timeout` seconds (or none
/// yet), zero effort (position mode: action 0, the default pose) is commanded at the
/// control rate.
///
/// Floating base: a policy whose observation reads base quantities also subscribes
/// `~odometry_topic` (nav_msgs/Odometry) and, with `~base_orientation_source imu`,
/// `~imu_topic` (sensor_msgs/Imu); base_state.h maps their fields, BaseStateSync
/// (sim/base_state_sync.h) holds a joint state until the base messages of its instant
/// (stamped at most `~base_state_max_lag` before it) arrived. A base message with a
/// non-finite field or a non-unit quaternion is rejected with a throttled error naming the
/// field (the last good one is kept); a joint state whose base state is missing or stale
/// is refused with an error saying so (a warning while none arrived yet), and the
/// watchdog commands zero effort.
///
/// Threads: with `~inline_joint_states` (default) joint-state and base-state messages
/// are handled in the thread that delivers them (roscpp's network thread; in a nodelet
/// manager the publisher's own thread, zero-copy), not queued for the spinner: the queue
/// costs a thread wake-up per state, most of the latency tail on a loaded machine
/// (`./trpo bench controller`). Policy messages, the watchdog timer and diagnostics run
/// on the node's callback queue; a mutex serialises them with the handlers. Commands are
/// published as shared pointers, so a subscriber in the same process receives the
/// message object itself.
///
/// Diagnostics (/diagnostics every ~diagnostic_period s): status "controller: <node name>"
/// with policy version, task, target and achieved rate (Hz), watchdog (ok / waiting for
/// joint states / tripped), base state (not observed / ok / why not), seconds since good
/// joint state, and counters (joint states received and rejected, rejected base states,
/// commands, zero-effort commands, non-finite actions, rejected policies, last
/// rejection). Level: ERROR without a policy or once the watchdog tripped, WARN while
/// waiting for a first joint state, OK while controlling.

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

#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/ros/base_state.h"
#include "trpo_ros/sim/base_state_sync.h"
#include "trpo_ros/sim/policy_controller.h"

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
    return controller_ ? controller_->period() : 0.0;
  }

 private:
  static PolicyNodeSettings readSettings(const ros::NodeHandle& private_node);
  PolicyControllerSettings controllerSettings() const;

  void onJointState(const sensor_msgs::JointState::ConstPtr& msg);
  void onPolicy(const PolicyParams::ConstPtr& msg);
  void onWatchdog(const ros::TimerEvent& event);
  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg);
  void onImu(const sensor_msgs::Imu::ConstPtr& msg);
  /// The rest with mutex_ held. answer(): the controller's answer to `msg`, published.
  void answer(const sensor_msgs::JointState& msg);
  /// Answers pending_joint_state_ once the base messages it needs are there.
  void answerPending();
  void onBadBaseState(const std::string& what, const std::string& problem);
  /// Runs `controller` from now on (mutex_ held): topics, layout, synchroniser, watchdog.
  void installController(std::unique_ptr<PolicyController> controller);
  /// Subscribes the base topics the running policy needs (once); a fresh synchroniser.
  void subscribeBaseState();
  std::string baseStateSummary() const;
  /// The stamp of `header` (s), or now if unstamped.
  static double stampOf(const std_msgs::Header& header);
  /// ROS time now (s); the clock may read 0 (use_sim_time before the first /clock).
  static double rosNow();
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);
  void publishCommand();

  PolicyNodeSettings settings_;
  BaseOrientationSource orientation_source_;  ///< settings_.base_orientation_source, parsed
  std::unique_ptr<PolicyController> controller_;
  ros::Time last_good_state_;  ///< receipt time of the last accepted joint state
  bool have_good_state_ = false;
  bool stale_ = true;          ///< watchdog state, for logging transitions once
  std::string policy_error_;   ///< why there is no policy (repeated while joint states arrive)
  TaskInputs base_inputs_;     ///< the last good base state (base fields only)
  BaseStateSync base_sync_;    ///< the running policy's base-state messages
  /// A joint state waiting for the base state of its instant (base_sync_.pending()).
  sensor_msgs::JointState::ConstPtr pending_joint_state_;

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
