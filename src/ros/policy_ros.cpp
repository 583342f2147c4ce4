#include "trpo_ros/ros/policy_ros.h"

#include <dirent.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "trpo_ros/ros/control_conversions.h"
#include <boost/make_shared.hpp>
#include <diagnostic_msgs/DiagnosticStatus.h>

#include "trpo_ros/ros/base_state.h"
#include "trpo_ros/ros/parameters.h"
#include "trpo_ros/ros/policy_conversions.h"
#include "trpo_ros/sim/environment.h"

namespace trpo_ros {

void InlineCallbackQueue::addCallback(const ros::CallbackInterfacePtr& callback, uint64_t) {
  callback->call();
}

std::string setRealtimePriority(int priority) {
  DIR* tasks = opendir("/proc/self/task");
  if (tasks == nullptr) return std::string("cannot list /proc/self/task: ") + std::strerror(errno);
  sched_param parameters{};
  parameters.sched_priority = priority;
  std::string error;
  for (dirent* entry = readdir(tasks); entry != nullptr; entry = readdir(tasks)) {
    const pid_t thread = static_cast<pid_t>(std::atoi(entry->d_name));
    if (thread > 0 && sched_setscheduler(thread, SCHED_FIFO, &parameters) != 0 && error.empty()) {
      error = std::string("sched_setscheduler(SCHED_FIFO, ") + std::to_string(priority) +
              "): " + std::strerror(errno);
    }
  }
  closedir(tasks);
  return error;
}

PolicyNodeSettings PolicyRos::readSettings(const ros::NodeHandle& private_node) {
  PolicyNodeSettings s;
  ParameterReader p(private_node);
  p.read("policy", &s.policy);
  p.read("task_file", &s.task_file);
  p.read("task_directory", &s.task_directory);
  p.read("command_units", &s.command_units);
  parseCommandUnits(s.command_units);
  p.read("control_rate", &s.control_rate);
  p.read("watchdog_timeout", &s.watchdog_timeout);
  p.read("ignore_extra_joints", &s.ignore_extra_joints);
  p.read("realtime_priority", &s.realtime_priority);
  p.read("inline_joint_states", &s.inline_joint_states);
  p.read("diagnostic_period", &s.diagnostic_period);
  p.read("odometry_topic", &s.odometry_topic);
  p.read("imu_topic", &s.imu_topic);
  p.read("base_orientation_source", &s.base_orientation_source);
  parseBaseOrientationSource(s.base_orientation_source);
  p.read("base_state_max_lag", &s.base_state_max_lag);
  if (!std::isfinite(s.base_state_max_lag) || s.base_state_max_lag < 0.0) {
    throw std::invalid_argument("~base_state_max_lag must be >= 0 s (0: half the control period), got " +
                                std::to_string(s.base_state_max_lag));
  }
  if (s.odometry_topic.empty() || s.imu_topic.empty()) {
    throw std::invalid_argument("~odometry_topic and ~imu_topic must not be empty");
  }
  if (!std::isfinite(s.diagnostic_period) || s.diagnostic_period <= 0.0) {
    throw std::invalid_argument("~diagnostic_period must be > 0 s, got " +
                                std::to_string(s.diagnostic_period));
  }
  if (s.realtime_priority < 0 || s.realtime_priority > 99) {
    throw std::invalid_argument("~realtime_priority must be 0 (off) or 1..99, got " +
                                std::to_string(s.realtime_priority));
  }
  if (!std::isfinite(s.control_rate) || s.control_rate < 0.0) {
    throw std::invalid_argument("~control_rate must be >= 0 Hz (0: the task's), got " +
                                std::to_string(s.control_rate));
  }
  if (!std::isfinite(s.watchdog_timeout) || s.watchdog_timeout <= 0.0) {
    throw std::invalid_argument("~watchdog_timeout must be > 0 s, got " +
                                std::to_string(s.watchdog_timeout));
  }
  p.warnUnread();
  return s;
}

PolicyRos::PolicyRos(ros::NodeHandle node, ros::NodeHandle private_node)
    : settings_(readSettings(private_node)),
      orientation_source_(parseBaseOrientationSource(settings_.base_orientation_source)),
      node_(node),
      updater_(node, private_node, private_node.getNamespace()) {
  ROS_INFO_STREAM_NAMED("controller",
                        "controller: policy file '" << settings_.policy << "', task_file '"
                            << settings_.task_file << "', control_rate "
                            << settings_.control_rate << " Hz (0: the task's), watchdog_timeout "
                            << settings_.watchdog_timeout << " s, ignore_extra_joints "
                            << settings_.ignore_extra_joints << ", realtime_priority "
                            << settings_.realtime_priority << ", inline_joint_states "
                            << settings_.inline_joint_states);
  if (settings_.realtime_priority > 0) {
    const std::string error = setRealtimePriority(settings_.realtime_priority);
    if (!error.empty()) {
      ROS_ERROR_STREAM_NAMED("controller", "controller: realtime_priority "
                                               << settings_.realtime_priority
                                               << " not applied (normal scheduling): " << error);
    }
  }
  command_publisher_ = node.advertise<std_msgs::Float64MultiArray>("command", 10);
  if (!settings_.policy.empty()) {
    // A deploy given a file it cannot use stops at once (deploy.launch marks this node
    // required): waiting on /policy is only for a controller given no file.
    try {
      setPolicy(loadPolicyFile(settings_.policy));
    } catch (const std::exception& error) {
      throw std::invalid_argument(std::string("policy file rejected: ") + error.what());
    }
  }
  ros::SubscribeOptions options;
  options.initByFullCallbackType<const sensor_msgs::JointState::ConstPtr&>(
      "joint_states", 10,
      [this](const sensor_msgs::JointState::ConstPtr& msg) { onJointState(msg); });
  options.transport_hints = ros::TransportHints().tcpNoDelay();
  if (settings_.inline_joint_states) {
    options.callback_queue = &inline_queue_;
    // Two delivering threads (network, a local publisher) serialise on mutex_ instead of
    // one of them being told to try again later.
    options.allow_concurrent_callbacks = true;
  }
  joint_state_subscriber_ = node.subscribe(options);
  policy_subscriber_ = node.subscribe("policy", 1, &PolicyRos::onPolicy, this);

  updater_.setHardwareID("none");
  updater_.add("controller", this, &PolicyRos::diagnose);
  reported_at_ = ros::WallTime::now();
  diagnostics_timer_ = node.createWallTimer(
      ros::WallDuration(settings_.diagnostic_period),
      [this](const ros::WallTimerEvent&) { updater_.force_update(); });
}

void PolicyRos::setPolicy(const PolicyFileContents& contents) {
  std::unique_ptr<Controller> controller = makeController(contents);
  std::lock_guard<std::mutex> lock(mutex_);
  installController(std::move(controller));
}

std::unique_ptr<PolicyRos::Controller> PolicyRos::makeController(const PolicyFileContents& contents) const {
  auto controller = std::make_unique<Controller>();
  controller->contents = contents;
  // A version-2 policy file, or a /policy message, carries its task definition and control
  // period: no task file or MuJoCo model is needed (a robot's computer). Else the task
  // resolves by name or file.
  const DeploymentRecipe& recipe = contents.recipe;
  const bool self_contained = settings_.task_file.empty() && !recipe.task_definition.empty();
  // Named <task>.yaml so that a definition without `name:` still names the policy's task.
  controller->task = self_contained ? parseTaskFile(recipe.task_definition,
                                                    "(policy file)/" + contents.task + ".yaml",
                                                    /*require_model=*/false)
                                    : resolveTask(contents.task, settings_.task_file,
                                                  settings_.task_directory);
  const Task& task = controller->task;
  if (task.name != contents.task) {
    throw std::invalid_argument("policy is for task '" + contents.task + "', ~task_file '" +
                                settings_.task_file + "' defines task '" + task.name + "'");
  }
  // Which base-state messages the observation reads (none for a fixed-base task);
  // contact forces are refused here.
  controller->base_needs =
      baseStateNeeds(task, orientation_source_);
  const PolicyArchitecture& a = contents.architecture;
  const int actions = task.isDiscrete() ? task.numActions() : task.controlSize();
  const std::string expected_distribution = task.isDiscrete() ? "categorical" : "gaussian";
  if (a.distribution != expected_distribution || a.observation_size != task.observationSize() ||
      a.action_size != actions) {
    std::ostringstream message;
    message << "policy (" << a.distribution << ", " << a.observation_size << " observations, "
            << a.action_size << " actions) does not fit task '" << task.name << "' ("
            << expected_distribution << ", " << task.observationSize() << " observations, "
            << actions << " actions)";
    throw std::invalid_argument(message.str());
  }
  for (const std::string& joint : task.observationJoints()) {
    if (std::find(contents.joint_names.begin(), contents.joint_names.end(), joint) ==
        contents.joint_names.end()) {
      throw std::invalid_argument("policy joint_names (" + joinNames(contents.joint_names) +
                                  ") lack joint '" + joint + "' that task '" + task.name +
                                  "' observes");
    }
  }
  if (contents.action_low.size() != 0 && contents.action_low.size() != task.controlSize()) {
    throw std::invalid_argument("policy has " + std::to_string(contents.action_low.size()) +
                                " action bounds, task '" + task.name + "' has " +
                                std::to_string(task.controlSize()) + " actuators");
  }
  controller->policy = std::make_unique<StochasticPolicy>(makePolicy(contents));

  // The control period (unless ~control_rate is set) and, in physical units, the gears
  // (efforts) or the actuators' joints (position targets): from a policy file's recipe or
  // the task file, else from the task's model.
  const CommandUnits units = parseCommandUnits(settings_.command_units);
  const bool position = task.action_mode == ActionMode::kPosition;
  const bool physical = units == CommandUnits::kEffort;
  Eigen::VectorXd gear = Eigen::VectorXd::Ones(task.controlSize());
  std::vector<std::string> joints;
  if (self_contained && recipe.actuator_joints.size() == task.actuators.size()) {
    joints = recipe.actuator_joints;
  } else if (task.declared_actuators.size() == task.actuators.size()) {
    for (const ActuatorDeclaration& a : task.declared_actuators) joints.push_back(a.joint);
  }
  const bool have_period =
      settings_.control_rate > 0.0 || (self_contained && recipe.control_period > 0.0);
  const bool have_gear = self_contained && recipe.actuator_gear.size() == task.controlSize();
  if (!have_period || (physical && !position && !have_gear) ||
      (physical && position && joints.empty())) {
    EnvironmentSettings environment;
    environment.task = task.name;
    environment.task_file = settings_.task_file;
    environment.task_directory = settings_.task_directory;
    try {
      const Environment model(environment);
      controller->period = model.dt();
      if (physical && !position) gear = commandScale(model.model(), units);
      joints = model.actuatorJoints();
    } catch (const ModelError& error) {
      throw std::invalid_argument(error.what());
    }
  } else {
    if (self_contained && recipe.control_period > 0.0) controller->period = recipe.control_period;
    if (physical && !position) {
      for (Eigen::Index a = 0; a < recipe.actuator_gear.size(); ++a) {
        if (!std::isfinite(recipe.actuator_gear[a]) || recipe.actuator_gear[a] == 0.0) {
          throw std::invalid_argument("policy file: actuator '" + task.actuators[a] +
                                      "' has gear " + std::to_string(recipe.actuator_gear[a]) +
                                      ": efforts cannot be computed; use ~command_units normalized");
        }
      }
      gear = recipe.actuator_gear;
    }
  }
  // JointGroupPositionController: target q* = default + scale x action (m or rad); else
  // efforts (gear x control) or the control, within the policy's action bounds.
  const Eigen::Index n = task.controlSize();
  const bool bounded = contents.action_low.size() == n;
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::VectorXd low = bounded ? contents.action_low : Eigen::VectorXd::Constant(n, -inf);
  const Eigen::VectorXd high = bounded ? contents.action_high : Eigen::VectorXd::Constant(n, inf);
  if (physical && position) {
    controller->command = positionMapping(task.pd);
  } else {
    controller->command = CommandMapping{Eigen::VectorXd::Zero(n), gear, low, high};
  }
  if (settings_.control_rate > 0.0) controller->period = 1.0 / settings_.control_rate;
  controller->observation.resize(task.observationSize());
  controller->history = ObservationHistory(task);
  controller->action.resize(controller->policy->actionSize());
  controller->control.resize(task.controlSize());
  controller->command_joints = physical && position ? joints : task.actuators;
  return controller;
}

void PolicyRos::installController(std::unique_ptr<Controller> controller) {
  const Task& task = controller->task;
  const PolicyFileContents& contents = controller->contents;
  const bool new_period = !controller_ || controller_->period != controller->period;
  controller_ = std::move(controller);
  subscribeBaseState();
  // Position targets are named by joint (JointGroupPositionController), efforts and
  // normalised controls by actuator.
  command_layout_ = commandLayout(controller_->command_joints);
  next_command_ = 0.0;
  if (new_period) {
    watchdog_timer_ = node_.createTimer(ros::Duration(controller_->period), &PolicyRos::onWatchdog,
                                        this);
  }
  ROS_INFO_STREAM_NAMED("controller", "controller: running policy version "
                                          << contents.policy_version << " of task '" << task.name
                                          << "' at " << 1.0 / controller_->period
                                          << " Hz; joints " << joinNames(contents.joint_names)
                                          << "; actuators " << joinNames(task.actuators)
                                          << baseStateSummary());
}

std::string PolicyRos::baseStateSummary() const {
  const BaseStateNeeds& needs = controller_->base_needs;
  if (!needs.odometry && !needs.imu) return "";
  std::string topics;
  if (needs.odometry) topics += " " + odometry_subscriber_.getTopic() + " (nav_msgs/Odometry)";
  if (needs.imu) topics += " " + imu_subscriber_.getTopic() + " (sensor_msgs/Imu)";
  return "; base state from" + topics + ": " + needs.description;
}

void PolicyRos::subscribeBaseState() {
  // A policy's observation fixes which base messages count; a new policy starts afresh.
  odometry_ = BaseSourceStatus();
  imu_ = BaseSourceStatus();
  pending_joint_state_.reset();
  // Handled like joint states (~inline_joint_states): either may complete a state.
  const auto configure = [this](ros::SubscribeOptions* options) {
    options->transport_hints = ros::TransportHints().tcpNoDelay();
    if (settings_.inline_joint_states) {
      options->callback_queue = &inline_queue_;
      options->allow_concurrent_callbacks = true;
    }
  };
  if (controller_->base_needs.odometry && !odometry_subscriber_) {
    ros::SubscribeOptions options;
    options.initByFullCallbackType<const nav_msgs::Odometry::ConstPtr&>(
        settings_.odometry_topic, 10,
        [this](const nav_msgs::Odometry::ConstPtr& msg) { onOdometry(msg); });
    configure(&options);
    odometry_subscriber_ = node_.subscribe(options);
  }
  if (controller_->base_needs.imu && !imu_subscriber_) {
    ros::SubscribeOptions options;
    options.initByFullCallbackType<const sensor_msgs::Imu::ConstPtr&>(
        settings_.imu_topic, 10, [this](const sensor_msgs::Imu::ConstPtr& msg) { onImu(msg); });
    configure(&options);
    imu_subscriber_ = node_.subscribe(options);
  }
}

void PolicyRos::onPolicy(const PolicyParams::ConstPtr& msg) {
  // Parsing the task and building the network happen before the joint-state mutex is
  // taken: the control loop only waits for the swap.
  std::unique_ptr<Controller> controller;
  std::string rejection;
  try {
    controller = makeController(fromMsg(*msg));
  } catch (const std::exception& error) {
    rejection = error.what();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (controller) {
    installController(std::move(controller));
  } else {
    ++rejected_policies_;
    last_rejection_ = "policy message: " + rejection;
    if (!controller_) policy_error_ = "policy message rejected: " + rejection;
    ROS_ERROR_STREAM_NAMED("controller", "controller: policy message version "
                                             << msg->version << " rejected: " << rejection
                                             << (controller_ ? "; keeping the running policy"
                                                             : "; still waiting for a policy"));
  }
}

bool PolicyRos::computeControl() {
  Controller& c = *controller_;
  c.policy->meanAction(c.observation, c.action);
  if (c.task.isDiscrete()) {
    c.task.controlFromAction(c.action, c.control);
  } else {
    c.control = c.action;
  }
  if (c.contents.action_low.size() == c.control.size()) {
    c.control = c.control.cwiseMax(c.contents.action_low).cwiseMin(c.contents.action_high);
  }
  // Position mode: the Environment clamps the action to [-1, 1] before q* = q0 + s a.
  if (c.task.action_mode == ActionMode::kPosition) c.control = c.control.cwiseMax(-1.0).cwiseMin(1.0);
  return c.control.allFinite();
}

void PolicyRos::onJointState(const sensor_msgs::JointState::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++joint_states_;
  if (!controller_) {
    // Repeated (throttled) so that the reason reaches whoever starts listening later.
    if (policy_error_.empty()) {
      ROS_WARN_STREAM_THROTTLE_NAMED(5.0, "controller",
                                     "controller: joint states arrive but there is no policy yet");
    } else {
      ROS_ERROR_STREAM_THROTTLE_NAMED(5.0, "controller",
                                      "controller: no policy to run: " << policy_error_);
    }
    return;
  }
  if (!readsBase()) {
    answer(*msg);
    return;
  }
  // Kept until the base state of its instant arrives (on its own connection, it may come
  // just after), for at most watchdog_timeout.
  pending_joint_state_ = msg;
  const ros::Time now = ros::Time::now();
  pending_received_ = now.isZero() ? ros::Time(stampOf(msg->header)) : now;
  answerPending();
  if (!pending_joint_state_) return;
  const std::string stale = staleBaseState();
  if (stale.empty()) return;
  const bool never = (controller_->base_needs.odometry && !odometry_.have) ||
                     (controller_->base_needs.imu && !imu_.have);
  if (never) {
    ROS_WARN_STREAM_THROTTLE_NAMED(5.0, "controller", "controller: joint state waits: " << stale);
    return;
  }
  ++rejected_joint_states_;
  last_rejection_ = "joint state: " + stale;
  ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, "controller",
                                  "controller: joint state not used: " << stale
                                      << "; no command from it (the watchdog commands zero effort)");
}

bool PolicyRos::readsBase() const {
  return controller_->base_needs.odometry || controller_->base_needs.imu;
}

double PolicyRos::stampOf(const std_msgs::Header& header) {
  return header.stamp.isZero() ? ros::Time::now().toSec() : header.stamp.toSec();
}

std::string PolicyRos::staleBaseState() const {
  const auto check = [this](bool needed, const BaseSourceStatus& source, const std::string& what,
                            const ros::Subscriber& subscriber) -> std::string {
    if (!needed) return "";
    const std::string name = what + " on " + subscriber.getTopic();
    if (!source.have) return "no good " + name + " yet (the policy observes the base)";
    const double age = (ros::Time::now() - source.received).toSec();
    if (age > settings_.watchdog_timeout) {
      std::ostringstream message;
      message << "base state stale: the last good " << name << " is " << age
              << " s old (watchdog_timeout " << settings_.watchdog_timeout << " s)";
      return message.str();
    }
    return "";
  };
  const BaseStateNeeds& needs = controller_->base_needs;
  const std::string odometry = check(needs.odometry, odometry_, "nav_msgs/Odometry", odometry_subscriber_);
  return odometry.empty() ? check(needs.imu, imu_, "sensor_msgs/Imu", imu_subscriber_) : odometry;
}

void PolicyRos::answerPending() {
  if (!pending_joint_state_) return;
  const ros::Time now = ros::Time::now();
  if (!now.isZero() && (now - pending_received_).toSec() > settings_.watchdog_timeout) {
    pending_joint_state_.reset();  // too old to answer
    return;
  }
  // The command answers a joint state with the base state of the same instant: a base
  // message stamped up to ~base_state_max_lag before the joint state (default half a
  // period), else it waits for the next one (joint states and odometry travel on separate
  // connections, so either may arrive first).
  const double stamp = stampOf(pending_joint_state_->header);
  const double lag = settings_.base_state_max_lag > 0.0 ? settings_.base_state_max_lag
                                                         : 0.5 * controller_->period;
  const BaseStateNeeds& needs = controller_->base_needs;
  if (needs.odometry && !(odometry_.have && odometry_.stamp >= stamp - lag)) return;
  if (needs.imu && !(imu_.have && imu_.stamp >= stamp - lag)) return;
  const sensor_msgs::JointState::ConstPtr msg = std::move(pending_joint_state_);
  pending_joint_state_.reset();
  answer(*msg);
}

void PolicyRos::onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!controller_ || !controller_->base_needs.odometry) return;
  const bool orientation = orientation_source_ == BaseOrientationSource::kOdometry;
  try {
    baseStateFromOdometry(*msg, orientation, &base_inputs_);
  } catch (const std::exception& error) {
    onBadBaseState("nav_msgs/Odometry on " + odometry_subscriber_.getTopic(), error.what());
    return;
  }
  markReceived(msg->header, &odometry_);
  answerPending();
}

void PolicyRos::onImu(const sensor_msgs::Imu::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!controller_ || !controller_->base_needs.imu) return;
  try {
    baseStateFromImu(*msg, &base_inputs_);
  } catch (const std::exception& error) {
    onBadBaseState("sensor_msgs/Imu on " + imu_subscriber_.getTopic(), error.what());
    return;
  }
  markReceived(msg->header, &imu_);
  answerPending();
}

void PolicyRos::markReceived(const std_msgs::Header& header, BaseSourceStatus* source) {
  const ros::Time now = ros::Time::now();
  source->have = true;
  source->stamp = stampOf(header);
  source->received = now.isZero() ? ros::Time(source->stamp) : now;
}

void PolicyRos::onBadBaseState(const std::string& what, const std::string& problem) {
  ++rejected_base_states_;
  last_rejection_ = what + ": " + problem;
  ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, "controller",
                                  "controller: " << what << " rejected: " << problem
                                      << "; keeping the last good base state (stale after "
                                      << settings_.watchdog_timeout << " s: watchdog_timeout)");
}

void PolicyRos::answer(const sensor_msgs::JointState& msg) {
  try {
    Controller& c = *controller_;
    observationFromJointState(msg, c.task, c.contents.joint_names, settings_.ignore_extra_joints,
                              base_inputs_, &c.joint_state_binding, &c.observation);
  } catch (const std::exception& error) {
    ++rejected_joint_states_;
    last_rejection_ = std::string("joint state: ") + error.what();
    ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, "controller",
                                    "controller: joint state rejected: " << error.what());
    return;
  }
  const ros::Time now = ros::Time::now();
  const ros::Time stamp_time = msg.header.stamp.isZero() ? now : msg.header.stamp;
  // Under /use_sim_time the clock reads 0 until the first /clock message: age from the stamp.
  last_good_state_ = now.isZero() ? stamp_time : now;
  have_good_state_ = true;
  if (stale_) {
    ROS_INFO_STREAM_NAMED("controller", "controller: joint states arriving, controlling");
    stale_ = false;
  }
  const double stamp = stamp_time.toSec();
  const double period = controller_->period;
  // Seconds until the next control instant: more than half a period early means this
  // state falls between two instants (decimated); more than two periods early means the
  // clock jumped back, and a state more than a period late restarts the schedule.
  const bool again = stamp == last_command_stamp_;
  if (!again) {  // else the same state again: answer it again
    const double early = next_command_ - stamp;
    const bool scheduled = next_command_ != 0.0 && early <= 2.0 * period;
    if (scheduled && early > 0.5 * period) return;
    next_command_ = (scheduled && early > -period ? next_command_ : stamp) + period;
  }
  last_command_stamp_ = stamp;
  ObservationHistory& history = controller_->history;
  if (history.active()) {
    // The state answered again is completed as the first time: its memory is not advanced.
    if (again) {
      history.repeat(controller_->observation);
    } else {
      history.complete(controller_->observation);
    }
  }
  if (!computeControl()) {
    ++non_finite_actions_;
    ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, "controller",
                                    "controller: the policy's action is not finite; no command");
    return;
  }
  ++commands_;
  if (history.active()) history.setLastCommand(controller_->control);
  publishControl(controller_->control);
}

void PolicyRos::onWatchdog(const ros::TimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!controller_) return;
  const double age = (ros::Time::now() - last_good_state_).toSec();
  if (have_good_state_ && age <= settings_.watchdog_timeout) return;
  if (!stale_) {
    ROS_WARN_STREAM_NAMED("controller", "controller: no good joint state for "
                                            << age << " s (watchdog_timeout "
                                            << settings_.watchdog_timeout
                                            << " s): commanding zero effort"
                                            << (controller_->task.action_mode == ActionMode::kPosition
                                                    ? " (position mode: action 0, the default pose)"
                                                    : ""));
    stale_ = true;
  }
  next_command_ = 0.0;
  controller_->control.setZero();
  // The last action the robot got: zero (position mode: action 0, the default pose).
  if (controller_->history.active()) controller_->history.setLastCommand(controller_->control);
  ++zero_commands_;
  publishControl(controller_->control);
}

void PolicyRos::publishControl(const Eigen::Ref<const Eigen::VectorXd>& control) {
  // A new message each time, published by pointer: a subscriber in this process gets
  // this object (no serialisation), and may keep it.
  auto command = boost::make_shared<std_msgs::Float64MultiArray>();
  command->layout = command_layout_;
  command->data.resize(static_cast<std::size_t>(control.size()));
  for (Eigen::Index a = 0; a < control.size(); ++a) {
    command->data[static_cast<std::size_t>(a)] =
        controller_->command.command(a, control(a));
  }
  command_publisher_.publish(command);
}

void PolicyRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  using diagnostic_msgs::DiagnosticStatus;
  const ros::WallTime now = ros::WallTime::now();
  const double window = (now - reported_at_).toSec();
  const double achieved =
      window > 0.0 ? static_cast<double>(commands_ - reported_commands_) / window : 0.0;
  reported_commands_ = commands_;
  reported_at_ = now;
  const double age = have_good_state_ ? (ros::Time::now() - last_good_state_).toSec() : -1.0;
  std::string watchdog = "ok";
  if (!have_good_state_) {
    watchdog = "waiting for joint states";
  } else if (stale_) {
    watchdog = "tripped: zero effort";
  }
  if (!controller_) {
    status.summary(DiagnosticStatus::ERROR, "no policy: " + (policy_error_.empty()
                                                                 ? std::string("waiting for one")
                                                                 : policy_error_));
  } else if (!have_good_state_) {
    const std::string base = joint_states_ > 0 && readsBase() ? staleBaseState() : "";
    status.summary(DiagnosticStatus::WARN,
                   base.empty() ? "waiting for joint states; commanding zero effort"
                                : "waiting for the base state (" + base + "); commanding zero effort");
  } else if (stale_) {
    status.summaryf(DiagnosticStatus::ERROR,
                    "watchdog: no good joint state for %.3f s (watchdog_timeout %.3f s); "
                    "commanding zero effort",
                    age, settings_.watchdog_timeout);
  } else {
    status.summaryf(DiagnosticStatus::OK, "controlling at %.1f Hz", achieved);
  }
  status.add("policy version", controller_ ? controller_->contents.policy_version : 0U);
  status.add("task", controller_ ? controller_->contents.task : std::string());
  status.add("target rate", controller_ ? 1.0 / controller_->period : 0.0);
  status.add("achieved rate", achieved);
  status.add("watchdog", watchdog);
  std::string base = "not observed";
  if (controller_ && readsBase()) {
    base = staleBaseState();
    if (base.empty()) base = "ok";
  }
  status.add("base state", base);
  status.add("seconds since good joint state", age);
  status.add("joint states received", joint_states_);
  status.add("rejected joint states", rejected_joint_states_);
  status.add("rejected base states", rejected_base_states_);
  status.add("commands published", commands_);
  status.add("zero-effort commands", zero_commands_);
  status.add("non-finite actions", non_finite_actions_);
  status.add("rejected policies", rejected_policies_);
  status.add("last rejection", last_rejection_);
}

}  // namespace trpo_ros
