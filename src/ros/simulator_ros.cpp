#include "trpo_ros/ros/simulator_ros.h"

#include <cmath>
#include <stdexcept>

#include <boost/make_shared.hpp>
#include <diagnostic_msgs/DiagnosticStatus.h>
#include <mujoco/mujoco.h>
#include <ros/callback_queue.h>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Float64.h>

#include "trpo_ros/ros/model_visualization.h"
#include "trpo_ros/ros/control_conversions.h"
#include "trpo_ros/ros/parameters.h"
#include "trpo_ros/sim/robustness_evaluation.h"  // perturbedTask

namespace trpo_ros {

SimulatorSettings SimulatorRos::readSettings(const ros::NodeHandle& private_node) {
  SimulatorSettings s;
  ParameterReader p(private_node);
  p.read("task", &s.task);
  p.read("task_file", &s.task_file);
  p.read("task_directory", &s.task_directory);
  p.read("realtime_factor", &s.realtime_factor);
  p.read("auto_reset", &s.auto_reset);
  p.read("seed", &s.seed);
  p.read("start_paused", &s.start_paused);
  p.read("wait_for_command", &s.wait_for_command);
  p.read("command_timeout", &s.command_timeout);
  p.read("/use_sim_time", &s.publish_clock);
  p.read("command_units", &s.command_units);
  parseCommandUnits(s.command_units);
  p.read("visual_frame_prefix", &s.visual_frame_prefix);
  p.read("body_tf_rate", &s.body_tf_rate);
  p.read("diagnostic_period", &s.diagnostic_period);
  p.read("odometry_frame", &s.odometry_frame);
  p.read("base_frame", &s.base_frame);
  p.read("nominal", &s.nominal);
  p.read("mass_scale", &s.stand_in.mass_scale);
  p.read("friction_scale", &s.stand_in.friction_scale);
  p.read("motor_strength", &s.stand_in.motor_strength);
  p.read("command_delay", &s.stand_in.command_delay);
  p.read("push", &s.stand_in.push);
  p.read("joint_state_delay", &s.stand_in.joint_state_delay);
  p.read("joint_position_noise", &s.stand_in.joint_position_noise);
  p.read("joint_velocity_noise", &s.stand_in.joint_velocity_noise);
  s.stand_in.check();
  if (!std::isfinite(s.diagnostic_period) || s.diagnostic_period <= 0.0) {
    throw std::invalid_argument("~diagnostic_period must be > 0 s, got " +
                                std::to_string(s.diagnostic_period));
  }
  if (!std::isfinite(s.realtime_factor) || s.realtime_factor < 0.0) {
    throw std::invalid_argument("~realtime_factor must be >= 0 (0: as fast as possible), got " +
                                std::to_string(s.realtime_factor));
  }
  if (s.seed < 0) throw std::invalid_argument("~seed must be >= 0");
  if (!std::isfinite(s.body_tf_rate) || s.body_tf_rate < 0.0) {
    throw std::invalid_argument("~body_tf_rate must be >= 0 Hz (0: no body TF), got " +
                                std::to_string(s.body_tf_rate));
  }
  if (!std::isfinite(s.command_timeout) || s.command_timeout <= 0.0) {
    throw std::invalid_argument("~command_timeout must be > 0 s, got " +
                                std::to_string(s.command_timeout));
  }
  p.warnUnread();
  return s;
}

SimulatorRos::SimulatorRos(ros::NodeHandle node, ros::NodeHandle private_node)
    : settings_(readSettings(private_node)),
      queue_(dynamic_cast<ros::CallbackQueue*>(node.getCallbackQueue())) {
  if (queue_ == nullptr) {
    throw std::invalid_argument("SimulatorRos needs node handles with a ros::CallbackQueue");
  }
  EnvironmentSettings environment;
  environment.task = settings_.task;
  environment.task_file = settings_.task_file;
  environment.task_directory = settings_.task_directory;
  environment.seed = static_cast<std::uint64_t>(settings_.seed);
  environment.nominal = settings_.nominal;
  environment_ = std::make_unique<Environment>(environment);
  settings_.task = environment_->task().name;  // a task file names its own task
  const StandInSettings& stand_in = settings_.stand_in;
  if (stand_in.changesWorld()) {
    // The stand-in's world replaces the task's own terms, which only ~nominal switches off.
    if (!settings_.nominal && !environment_->task().robustness.empty()) {
      throw std::invalid_argument(
          "the task file " + environment_->task().source_file +
          " has its own randomization, observation_noise, action_delay or perturbation: give "
          "the stand-in's world there or as ~mass_scale, ~friction_scale, ~motor_strength, "
          "~command_delay and ~push (with ~nominal true), not both");
    }
    environment.task_definition = perturbedTask(environment_->task(), stand_in.world());
    environment.nominal = false;
    environment_ = std::make_unique<Environment>(environment);
  }
  sensors_ = std::make_unique<StandInSensors>(
      stand_in.joint_position_noise, stand_in.joint_velocity_noise,
      static_cast<int>(std::lround(stand_in.joint_state_delay / environment_->dt())),
      static_cast<std::uint64_t>(settings_.seed));
  command_ = Eigen::VectorXd::Zero(environment_->controlSize());
  command_mapping_ = commandMapping(*environment_, parseCommandUnits(settings_.command_units));
  // After the command mapping: its gears are the nominal model's (a controller's), which
  // a motor-strength draw at reset must not change.
  environment_->reset();
  paused_ = settings_.start_paused;

  joint_state_.name = environment_->jointNames();
  const std::size_t joints = joint_state_.name.size();
  joint_state_.position.resize(joints);
  joint_state_.velocity.resize(joints);
  joint_state_.effort.resize(joints);

  if (stand_in.changesWorld() || stand_in.joint_state_delay > 0.0 ||
      stand_in.joint_position_noise > 0.0 || stand_in.joint_velocity_noise > 0.0) {
    ROS_INFO_STREAM_NAMED("simulator",
                          "simulator: stand-in robot: mass x" << stand_in.mass_scale
                              << ", friction x" << stand_in.friction_scale << ", motor strength x"
                              << stand_in.motor_strength << ", command delay "
                              << stand_in.command_delay << " s, pushes " << stand_in.push
                              << " m/s, joint states " << sensors_->delaySteps()
                              << " steps late, noise U(+-" << stand_in.joint_position_noise
                              << ") on positions, U(+-" << stand_in.joint_velocity_noise
                              << ") on velocities");
  }
  ROS_INFO_STREAM_NAMED("simulator",
                        "simulator: task " << settings_.task << " (model "
                            << environment_->modelFile() << "), dt " << environment_->dt()
                            << " s, " << joints << " joints, " << environment_->controlSize()
                            << " actuators; realtime_factor " << settings_.realtime_factor
                            << (settings_.realtime_factor == 0.0 ? " (as fast as possible)" : "")
                            << ", auto_reset " << settings_.auto_reset << ", seed "
                            << settings_.seed << ", start_paused " << settings_.start_paused
                            << ", wait_for_command " << settings_.wait_for_command
                            << " (timeout " << settings_.command_timeout << " s)"
                            << ", publish /clock " << settings_.publish_clock
                            << ", command_units " << settings_.command_units
                            << ", body TF '" << settings_.visual_frame_prefix << "*' at "
                            << settings_.body_tf_rate << " Hz");

  joint_state_publisher_ = node.advertise<sensor_msgs::JointState>("joint_states", 10);
  episode_return_publisher_ = private_node.advertise<std_msgs::Float64>("episode_return", 10);
  if (environment_->baseJoint() >= 0) {
    const mjModel* model = environment_->model();
    const char* body = mj_id2name(model, mjOBJ_BODY, model->jnt_bodyid[environment_->baseJoint()]);
    base_frames_.odometry = settings_.odometry_frame;
    base_frames_.base = !settings_.base_frame.empty() ? settings_.base_frame : (body ? body : "base");
    odometry_publisher_ = node.advertise<nav_msgs::Odometry>("odom", 10);
    imu_publisher_ = node.advertise<sensor_msgs::Imu>("imu", 10);
    ROS_INFO_STREAM_NAMED("simulator", "simulator: floating base: " << odometry_publisher_.getTopic()
                                           << " (nav_msgs/Odometry, " << base_frames_.odometry
                                           << " -> " << base_frames_.base << ") and "
                                           << imu_publisher_.getTopic() << " (sensor_msgs/Imu)");
  }
  if (settings_.publish_clock) {
    clock_publisher_ = node.advertise<rosgraph_msgs::Clock>("/clock", 10);
  }
  command_subscriber_ = node.subscribe("command", 10, &SimulatorRos::onCommand, this,
                                       ros::TransportHints().tcpNoDelay());
  reset_service_ = private_node.advertiseService("reset", &SimulatorRos::onReset, this);
  pause_service_ = private_node.advertiseService("pause", &SimulatorRos::onPause, this);
  step_service_ = private_node.advertiseService("step", &SimulatorRos::onStep, this);
  get_state_service_ = private_node.advertiseService("get_state", &SimulatorRos::onGetState, this);
  set_state_service_ = private_node.advertiseService("set_state", &SimulatorRos::onSetState, this);
  if (settings_.body_tf_rate > 0.0) {
    tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
    visual_publisher_ = private_node.advertise<visualization_msgs::MarkerArray>("visual", 1, true);
    visual_publisher_.publish(geomMarkers(environment_->model(), settings_.visual_frame_prefix));
  }

  updater_ = std::make_unique<diagnostic_updater::Updater>(node, private_node,
                                                           private_node.getNamespace());
  updater_->setHardwareID("none");
  updater_->add("simulation", this, &SimulatorRos::diagnose);
  reported_at_ = ros::WallTime::now();
  diagnostics_timer_ = node.createWallTimer(
      ros::WallDuration(settings_.diagnostic_period),
      [this](const ros::WallTimerEvent&) { updater_->force_update(); });
  publishJointStates();
}

void SimulatorRos::serve(ros::WallDuration timeout) { queue_->callAvailable(timeout); }

void SimulatorRos::spin() {
  const bool as_fast_as_possible = settings_.realtime_factor == 0.0;
  const ros::WallDuration period(as_fast_as_possible
                                     ? 0.0
                                     : environment_->dt() / settings_.realtime_factor);
  if (settings_.wait_for_command) waitForController();
  ros::WallTime next = ros::WallTime::now();
  while (running()) {
    if (paused_ || episode_over_) {
      serve(ros::WallDuration(0.05));
      next = ros::WallTime::now();
      continue;
    }
    if (as_fast_as_possible) {
      serve(ros::WallDuration(0.0));
    } else {
      // Serve callbacks (commands, services) until this step is due.
      for (ros::WallTime now = ros::WallTime::now(); now < next && running();
           now = ros::WallTime::now()) {
        serve(next - now);
      }
      next += period;
      // After a stall (a long service call, a loaded machine) continue from now rather
      // than run the missed steps in a burst.
      const ros::WallTime now = ros::WallTime::now();
      if (now - next > period * 5.0) next = now + period;
    }
    if (awaiting_command_) waitForCommand();
    if (!paused_ && !episode_over_ && running()) step();
  }
}

void SimulatorRos::waitForController() {
  ROS_INFO_STREAM_NAMED("simulator", "simulator: lockstep: waiting for a first command on "
                                         << command_subscriber_.getTopic());
  while (running() && commands_ == 0) {
    // The state published at construction found no controller yet: offer it again. Once
    // the offer reached a subscriber, the next waits until its answer is overdue
    // (command_timeout): a second answer still on its way would be taken for the answer
    // to the first step's state, and every later step would apply a command one late.
    publishJointStates();
    const double wait = joint_state_publisher_.getNumSubscribers() > 0 ? settings_.command_timeout : 0.1;
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(wait);
    for (ros::WallTime now = ros::WallTime::now(); now < until && commands_ == 0 && running();
         now = ros::WallTime::now()) {
      serve(until - now);
    }
  }
  awaiting_command_ = false;
  ROS_INFO_STREAM_NAMED("simulator", "simulator: controller connected, stepping");
}

void SimulatorRos::waitForCommand() {
  const ros::WallTime start = ros::WallTime::now();
  const ros::WallTime deadline = published_at_ + ros::WallDuration(settings_.command_timeout);
  for (ros::WallTime now = start; awaiting_command_ && now < deadline && running();
       now = ros::WallTime::now()) {
    serve(deadline - now);
  }
  ++lockstep_waits_;
  lockstep_wait_seconds_ += (ros::WallTime::now() - start).toSec();
  if (awaiting_command_) {
    ++lockstep_timeouts_;
    ROS_WARN_STREAM_THROTTLE_NAMED(5.0, "simulator",
                                   "simulator: no command " << settings_.command_timeout
                                       << " s after the joint state; stepping with the held one");
    awaiting_command_ = false;
  }
}

Eigen::Vector3d SimulatorRos::baseWorldVelocity() const {
  const mjtNum* velocity =
      environment_->data()->qvel + environment_->model()->jnt_dofadr[environment_->baseJoint()];
  return Eigen::Vector3d(velocity[0], velocity[1], velocity[2]);
}

void SimulatorRos::step() {
  const bool base = environment_->baseJoint() >= 0;
  const Eigen::Vector3d velocity_before = base ? baseWorldVelocity() : Eigen::Vector3d::Zero();
  const StepResult result = environment_->stepControl(command_);
  if (base) base_acceleration_ = (baseWorldVelocity() - velocity_before) / environment_->dt();
  ++steps_;
  clock_ += environment_->dt();
  episode_return_ += result.reward;
  if (settings_.publish_clock) {
    rosgraph_msgs::Clock clock;
    clock.clock = ros::Time(clock_);
    clock_publisher_.publish(clock);
  }
  if (result.diverged) {
    ROS_WARN_STREAM_NAMED("simulator",
                          "simulator: the simulation diverged (MuJoCo found a bad number in "
                          "qpos, qvel or qacc and reset its data): the episode ends here");
  }
  if (result.done()) {
    ++episodes_;
    std_msgs::Float64 episode_return;
    episode_return.data = episode_return_;
    episode_return_publisher_.publish(episode_return);
    ROS_INFO_STREAM_NAMED("simulator", "episode " << episodes_ << " "
                                           << (result.terminated ? "terminated" : "truncated")
                                           << " after " << environment_->episodeStep()
                                           << " steps, return " << episode_return_);
    // The terminal state is not published when resetting: the controller's next command
    // must answer the new episode's first state.
    if (settings_.auto_reset) {
      resetEpisode();
    } else {
      episode_over_ = true;
      ROS_INFO_STREAM_NAMED("simulator", "simulator: holding the final state; call ~reset");
    }
    episode_return_ = 0.0;
  }
  publishJointStates();
}

void SimulatorRos::resetEpisode() {
  environment_->reset();
  sensors_->clear();
  command_.setZero();
  base_acceleration_.setZero();
  episode_return_ = 0.0;
  episode_over_ = false;
}

void SimulatorRos::publishJointStates() {
  const mjData* data = environment_->data();
  const auto positions = environment_->jointPositions();
  const auto velocities = environment_->jointVelocities();
  for (std::size_t i = 0; i < joint_state_.name.size(); ++i) {
    joint_state_.position[i] = positions(static_cast<Eigen::Index>(i));
    joint_state_.velocity[i] = velocities(static_cast<Eigen::Index>(i));
    joint_state_.effort[i] = data->qfrc_actuator[environment_->jointDofs()[i]];
  }
  joint_state_.header.stamp = settings_.publish_clock ? ros::Time(clock_) : ros::Time::now();
  ++joint_state_.header.seq;
  // New messages each time, published by pointer: a subscriber in this process gets
  // these objects (no serialisation), and may keep them. The stand-in's sensors add their
  // noise and hold them for their delay; what is published is the measurement now due.
  StandInSensors::Measurement measurement;
  measurement.joints = boost::make_shared<sensor_msgs::JointState>(joint_state_);
  measureBaseState(joint_state_.header.stamp, &measurement);
  const StandInSensors::Measurement due = sensors_->measure(measurement);
  // The base state before the joint state that a controller answers (it waits for both).
  if (due.odometry) odometry_publisher_.publish(due.odometry);
  if (due.imu) imu_publisher_.publish(due.imu);
  joint_state_publisher_.publish(due.joints);
  publishBodyTransforms(joint_state_.header.stamp);
  // Lockstep: the next step waits for the command that answers this state, if anyone
  // listens and commands.
  awaiting_command_ = settings_.wait_for_command && joint_state_publisher_.getNumSubscribers() > 0 &&
                      command_subscriber_.getNumPublishers() > 0;
  published_at_ = ros::WallTime::now();
}

void SimulatorRos::measureBaseState(const ros::Time& stamp,
                                    StandInSensors::Measurement* measurement) {
  if (environment_->baseJoint() < 0) return;
  auto odometry = boost::make_shared<nav_msgs::Odometry>();
  odometryFromSimulation(environment_->model(), environment_->data(), environment_->baseJoint(),
                         base_frames_, odometry.get());
  odometry->header.stamp = stamp;
  odometry->header.seq = joint_state_.header.seq;
  measurement->odometry = odometry;
  auto imu = boost::make_shared<sensor_msgs::Imu>();
  imuFromSimulation(environment_->model(), environment_->data(), environment_->baseJoint(),
                    base_acceleration_, base_frames_, imu.get());
  imu->header.stamp = stamp;
  imu->header.seq = joint_state_.header.seq;
  measurement->imu = imu;
}

void SimulatorRos::publishBodyTransforms(const ros::Time& stamp) {
  if (!tf_broadcaster_) return;
  const ros::WallTime now = ros::WallTime::now();
  if ((now - body_tf_sent_).toSec() < 1.0 / settings_.body_tf_rate) return;
  body_tf_sent_ = now;
  // After mj_step the body poses are those of the step's start: recompute them for the
  // state just published. Only derived quantities change, so the future is unaffected
  // (and does not depend on when TF was sent).
  environment_->updateBodyPoses();
  bodyTransforms(environment_->model(), environment_->data(), settings_.visual_frame_prefix,
                 stamp, &body_transforms_);
  tf_broadcaster_->sendTransform(body_transforms_);
}

void SimulatorRos::onCommand(const std_msgs::Float64MultiArray::ConstPtr& msg) {
  try {
    commandFromMsg(*msg, environment_->actuatorNames(), &command_);
  } catch (const std::exception& error) {
    ++rejected_commands_;
    // One throttle per kind of problem, so a second kind is reported at once: the
    // throttle macro keeps its timer per call site, hence two identical-looking calls.
    if (msg->data.size() != environment_->actuatorNames().size()) {
      ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, "simulator", "command rejected: "
                                                            << error.what()
                                                            << "; holding the last good command");
    } else {
      ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, "simulator", "command rejected: "
                                                            << error.what()
                                                            << "; holding the last good command");
    }
    return;
  }
  // Efforts (N, N m) to controls, or position targets to actions: command_ holds what
  // Environment::stepControl takes.
  command_mapping_.toControl(command_, &command_);
  ++commands_;
  awaiting_command_ = false;
}

bool SimulatorRos::onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
  try {
    resetEpisode();
    publishJointStates();
  } catch (const std::exception& error) {
    response.success = false;
    response.message = std::string("reset failed: ") + error.what();
    ROS_ERROR_STREAM_NAMED("simulator", "simulator: " << response.message);
    return true;
  }
  response.success = true;
  response.message = "reset: new episode, command zeroed";
  ROS_INFO_STREAM_NAMED("simulator", "simulator: " << response.message);
  return true;
}

bool SimulatorRos::onPause(std_srvs::SetBool::Request& request,
                           std_srvs::SetBool::Response& response) {
  paused_ = request.data;
  response.success = true;
  response.message = paused_ ? "paused" : "running";
  ROS_INFO_STREAM_NAMED("simulator", "simulator: " << response.message);
  return true;
}

bool SimulatorRos::onStep(Step::Request& request, Step::Response& response) {
  if (!paused_) {
    ROS_ERROR_STREAM_NAMED("simulator",
                           "~step refused: the simulator is running; call ~pause true first");
    return false;
  }
  try {
    for (std::uint32_t i = 0; i < request.steps && running(); ++i) step();
    response.state = toMsg(environment_->snapshot());
  } catch (const std::exception& error) {
    ROS_ERROR_STREAM_NAMED("simulator", "simulator: ~step failed: " << error.what());
    return false;
  }
  return true;
}

bool SimulatorRos::onGetState(GetState::Request&, GetState::Response& response) {
  try {
    response.state = toMsg(environment_->snapshot());
  } catch (const std::exception& error) {
    ROS_ERROR_STREAM_NAMED("simulator", "simulator: ~get_state failed: " << error.what());
    return false;
  }
  return true;
}

bool SimulatorRos::onSetState(SetState::Request& request, SetState::Response& response) {
  try {
    environment_->restore(fromMsg(request.state));
  } catch (const std::exception& error) {
    response.success = false;
    response.message = std::string("set_state rejected: ") + error.what();
    ROS_ERROR_STREAM_NAMED("simulator", response.message);
    return true;
  }
  sensors_->clear();
  // The restored episode's return so far is not part of the state: count from here.
  episode_return_ = 0.0;
  base_acceleration_.setZero();
  episode_over_ = false;
  publishJointStates();
  response.success = true;
  response.message = "state set";
  return true;
}

void SimulatorRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  using diagnostic_msgs::DiagnosticStatus;
  const ros::WallTime now = ros::WallTime::now();
  const double wall = (now - reported_at_).toSec();
  const double achieved = wall > 0.0 ? (clock_ - reported_clock_) / wall : 0.0;
  const double steps_per_second =
      wall > 0.0 ? static_cast<double>(steps_ - reported_steps_) / wall : 0.0;
  const std::uint64_t waits = lockstep_waits_ - reported_waits_;
  const std::uint64_t timeouts = lockstep_timeouts_ - reported_timeouts_;
  const double mean_wait =
      waits > 0 ? (lockstep_wait_seconds_ - reported_wait_seconds_) / waits : 0.0;
  reported_at_ = now;
  reported_clock_ = clock_;
  reported_steps_ = steps_;
  reported_waits_ = lockstep_waits_;
  reported_timeouts_ = lockstep_timeouts_;
  reported_wait_seconds_ = lockstep_wait_seconds_;

  const char* state = paused_ ? "paused" : episode_over_ ? "episode over" : "running";
  const double target = settings_.realtime_factor;
  if (timeouts > 0) {
    status.summaryf(DiagnosticStatus::WARN,
                    "lockstep: %lu of %lu steps stepped without a command after %.3f s "
                    "(~command_timeout)",
                    static_cast<unsigned long>(timeouts), static_cast<unsigned long>(waits),
                    settings_.command_timeout);
  } else if (!paused_ && !episode_over_ && target > 0.0 && achieved < 0.9 * target) {
    status.summaryf(DiagnosticStatus::WARN, "real-time factor %.3f, below the target %.3f",
                    achieved, target);
  } else {
    status.summaryf(DiagnosticStatus::OK, "%s at real-time factor %.3f", state, achieved);
  }
  status.add("task", settings_.task);
  status.add("state", std::string(state));
  status.add("target real-time factor", target);
  status.add("achieved real-time factor", achieved);
  status.add("steps per second", steps_per_second);
  status.add("steps", steps_);
  status.add("episodes", episodes_);
  status.add("commands received", commands_);
  status.add("rejected commands", rejected_commands_);
  status.add("lockstep", settings_.wait_for_command);
  status.add("lockstep waits", lockstep_waits_);
  status.add("lockstep timeouts", lockstep_timeouts_);
  status.add("lockstep wait seconds", mean_wait);
}

}  // namespace trpo_ros
