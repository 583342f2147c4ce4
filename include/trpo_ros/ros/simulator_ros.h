#pragma once
/// @file simulator_ros.h
/// SimulatorRos (`simulator_node`, default name /simulator): one task's MuJoCo
/// simulation stepped at a real-time factor, with the command contract of ros_control's
/// JointGroupEffortController (JointGroupPositionController for a task in position
/// mode). Its topics, services and parameters are listed in README.md, "Node API".
///
/// Contracts:
/// - `command`: one entry per actuator, in actuator order and ~command_units
///   (command_units.h); a command of the wrong size or with a non-finite entry is
///   rejected (throttled error) and the last good one, zero at first, is held.
/// - One environment step (frame skip x MuJoCo timestep) every dt / realtime_factor wall
///   seconds, 0 = as fast as possible; with ~wait_for_command each step waits for the
///   command answering the last published joint state (lockstep).
/// - With /use_sim_time, /clock and every stamp are the simulated seconds since start,
///   summed over episodes (never back on a reset or ~set_state); else the wall clock.
/// - A floating base's `odom` and `imu` are published just before each joint state,
///   with its stamp, as a state estimator would (base_state.h).
/// - ~set_state either restores the whole state or changes nothing.
/// - Single-threaded: spin() steps and serves the node handles' callback queue between
///   steps (the global queue in simulator_node, a queue of its own in the nodelet).
///   Joint states are published as shared pointers: a controller in the same process
///   receives the message object itself.
/// - Diagnostics every ~diagnostic_period: WARN when the achieved real-time factor was
///   below 90% of a non-zero target over a report interval, or a lockstep wait timed out.

#include <atomic>
#include <memory>
#include <string>

#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>

#include "trpo_ros/ros/base_state.h"
#include "trpo_ros/ros/command_units.h"
#include "trpo_ros/ros/sim_state_conversions.h"
#include "trpo_ros/ros/stand_in.h"
#include <trpo_ros/GetState.h>
#include <trpo_ros/SetState.h>
#include <trpo_ros/Step.h>

#include "trpo_ros/sim/environment.h"

namespace trpo_ros {

/// Parameters of the simulator node, read once at start (private namespace).
struct SimulatorSettings {
  std::string task = "cartpole";   ///< ~task: a task name (the file's name when ~task_file is set)
  std::string task_file;           ///< ~task_file: a task file (YAML); overrides ~task
  std::string task_directory;      ///< ~task_directory: folder of <task>.yaml (default: the built-in tasks)
  double realtime_factor = 1.0;    ///< ~realtime_factor: sim seconds per wall second; 0 = max
  bool auto_reset = true;          ///< ~auto_reset: reset when an episode ends (else hold)
  int seed = 0;                    ///< ~seed: reset-noise seed (the first episode included)
  bool start_paused = false;       ///< ~start_paused: wait for ~pause false or ~step
  /// ~wait_for_command: lockstep with a controller. The first step waits for a first
  /// command (the initial state is offered again every 0.1 s while nobody subscribes,
  /// then every command_timeout, so that one answer at most is on its way), so the first
  /// episode is controlled from its start; then each step waits (up to command_timeout)
  /// for a command received after the last published joint state, when the joint states
  /// have subscribers and the command topic has publishers. So an as-fast-as-possible run
  /// (realtime_factor 0) controls every step, as in training.
  bool wait_for_command = false;
  /// ~command_timeout (wall s): then step with the held command. Commands carry no stamp:
  /// if the late answer still comes, it is taken for the next state's, and from there on
  /// each step applies the command one state late (/diagnostics warns of the timeout).
  double command_timeout = 1.0;
  bool publish_clock = false;      ///< /use_sim_time: publish /clock and stamp with it
  /// ~command_units: "effort" (N, N m: gear x control) or "normalized" (the control).
  std::string command_units = "effort";
  /// ~visual_frame_prefix: prefix of the body frames on TF and of the markers' frames.
  std::string visual_frame_prefix = "mujoco/";
  /// ~body_tf_rate (wall Hz): body poses on TF at most this often; 0 = never (and no
  /// markers). Limited because an as-fast-as-possible run steps thousands of times a second.
  double body_tf_rate = 30.0;
  double diagnostic_period = 1.0;  ///< ~diagnostic_period (wall s): /diagnostics interval
  /// ~odometry_frame: header.frame_id of `odom` (the world frame of the simulation).
  std::string odometry_frame = "odom";
  /// ~base_frame: child_frame_id of `odom` and frame_id of `imu`; empty: the base body's name.
  std::string base_frame;
  /// ~nominal: the task's randomization, observation_noise, action_delay and perturbation
  /// off (EnvironmentSettings::nominal): the model as loaded, as `./trpo deploy` runs it.
  bool nominal = false;
  /// A stand-in for a robot that is not the model (stand_in.h): ~mass_scale,
  /// ~friction_scale, ~motor_strength, ~command_delay, ~push, ~joint_state_delay,
  /// ~joint_position_noise, ~joint_velocity_noise; the defaults simulate the model exactly.
  StandInSettings stand_in;
};

/// The simulator node. Single-threaded: spin() serves callbacks between steps.
class SimulatorRos {
 public:
  /// Reads the settings, loads the task's model and resets it. `node`'s callback queue
  /// (the global one unless set) must be a ros::CallbackQueue: spin() serves it.
  /// @throws std::invalid_argument or ModelError (environment.h) on bad settings.
  SimulatorRos(ros::NodeHandle node, ros::NodeHandle private_node);

  /// Steps at the real-time factor until ros::ok() is false or stop() was called,
  /// serving the node's callback queue in between (the command is read before every step).
  void spin();
  /// Makes spin() return (from another thread) after its current step.
  void stop() { stop_requested_ = true; }

  const SimulatorSettings& settings() const { return settings_; }

 private:
  static SimulatorSettings readSettings(const ros::NodeHandle& private_node);

  /// One environment step with the held command; publishes the step's results.
  void step();
  void resetEpisode();
  void publishJointStates();
  /// `odom` and `imu` of a floating base, stamped `stamp`.
  /// `odom` and `imu` of a floating base at the current state, stamped `stamp`, into
  /// `measurement` (left null without one).
  void measureBaseState(const ros::Time& stamp, StandInSensors::Measurement* measurement);
  /// World linear velocity of the base's frame origin (free joint qvel, m/s).
  Eigen::Vector3d baseWorldVelocity() const;
  /// Body poses on TF, unless one was sent less than 1 / body_tf_rate wall seconds ago.
  void publishBodyTransforms(const ros::Time& stamp);
  /// Serves callbacks until a command arrives or command_timeout after the last publish.
  void waitForCommand();
  /// Serves callbacks, re-publishing the joint states, until a first command arrives.
  void waitForController();
  /// Serves callbacks of the node's queue for up to `timeout`.
  void serve(ros::WallDuration timeout);

  /// ros::ok() and no stop() yet.
  bool running() const { return ros::ok() && !stop_requested_; }
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  void onCommand(const std_msgs::Float64MultiArray::ConstPtr& msg);
  bool onReset(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  bool onPause(std_srvs::SetBool::Request& request, std_srvs::SetBool::Response& response);
  bool onStep(Step::Request& request, Step::Response& response);
  bool onGetState(GetState::Request& request, GetState::Response& response);
  bool onSetState(SetState::Request& request, SetState::Response& response);

  SimulatorSettings settings_;
  std::unique_ptr<Environment> environment_;
  std::unique_ptr<StandInSensors> sensors_;  ///< noise and delay of what is published
  Eigen::VectorXd command_;  ///< held command as a control (ctrl units), controlSize()
  CommandMapping command_mapping_;  ///< ~command_units to controls (commandMapping)
  bool paused_ = false;
  bool episode_over_ = false;  ///< ended without auto_reset: hold until ~reset or ~set_state
  double clock_ = 0.0;           ///< simulated seconds since start (the /clock value)
  double episode_return_ = 0.0;  ///< undiscounted return of the current episode so far
  std::uint64_t episodes_ = 0;   ///< episodes ended since start
  std::uint64_t commands_ = 0;     ///< good commands received
  bool awaiting_command_ = false;  ///< wait_for_command: no command since the last publish
  ros::WallTime published_at_;     ///< wall time of the last joint-state publish
  std::atomic<bool> stop_requested_{false};

  sensor_msgs::JointState joint_state_;  ///< the state to publish (copied into each message)
  BaseStateFrames base_frames_;
  /// Mean world acceleration of the base over the last step (m/s^2; 0 after a reset).
  Eigen::Vector3d base_acceleration_ = Eigen::Vector3d::Zero();
  ros::Publisher odometry_publisher_;
  ros::Publisher imu_publisher_;
  std::vector<geometry_msgs::TransformStamped> body_transforms_;  ///< reused, one per body
  ros::WallTime body_tf_sent_;           ///< wall time of the last body TF
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
  ros::Publisher visual_publisher_;
  // Counters for diagnostics, since start, and their values at the last report.
  std::uint64_t steps_ = 0;
  std::uint64_t rejected_commands_ = 0;
  std::uint64_t lockstep_waits_ = 0;
  std::uint64_t lockstep_timeouts_ = 0;
  double lockstep_wait_seconds_ = 0.0;
  std::uint64_t reported_steps_ = 0;
  std::uint64_t reported_waits_ = 0;
  std::uint64_t reported_timeouts_ = 0;
  double reported_wait_seconds_ = 0.0;
  double reported_clock_ = 0.0;
  ros::WallTime reported_at_;

  ros::CallbackQueue* queue_;            ///< the node handles' callback queue
  ros::Publisher joint_state_publisher_;
  ros::Publisher episode_return_publisher_;
  ros::Publisher clock_publisher_;
  ros::Subscriber command_subscriber_;
  ros::ServiceServer reset_service_;
  ros::ServiceServer pause_service_;
  ros::ServiceServer step_service_;
  ros::ServiceServer get_state_service_;
  ros::ServiceServer set_state_service_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::WallTimer diagnostics_timer_;
};

}  // namespace trpo_ros
