#include "trpo_ros/ros/policy_ros.h"

#include <dirent.h>
#include <sched.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <boost/make_shared.hpp>
#include <diagnostic_msgs/DiagnosticStatus.h>

#include "trpo_ros/ros/command_units.h"
#include "trpo_ros/ros/parameters.h"
#include "trpo_ros/ros/policy_conversions.h"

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
  auto controller = std::make_unique<PolicyController>(contents, controllerSettings());
  std::lock_guard<std::mutex> lock(mutex_);
  installController(std::move(controller));
}

PolicyControllerSettings PolicyRos::controllerSettings() const {
  PolicyControllerSettings s;
  s.task_file = settings_.task_file;
  s.task_directory = settings_.task_directory;
  s.command_units = parseCommandUnits(settings_.command_units);
  s.control_rate = settings_.control_rate;
  s.ignore_extra_joints = settings_.ignore_extra_joints;
  s.base_orientation_source = orientation_source_;
  return s;
}

void PolicyRos::installController(std::unique_ptr<PolicyController> controller) {
  const bool new_period = !controller_ || controller_->period() != controller->period();
  controller_ = std::move(controller);
  subscribeBaseState();
  // Position targets are named by joint (JointGroupPositionController), efforts and
  // normalised controls by actuator.
  command_layout_ = commandLayout(controller_->commandNames());
  if (new_period) {
    watchdog_timer_ = node_.createTimer(ros::Duration(controller_->period()), &PolicyRos::onWatchdog,
                                        this);
  }
  const PolicyFileContents& contents = controller_->contents();
  ROS_INFO_STREAM_NAMED("controller", "controller: running policy version "
                                          << contents.policy_version << " of task '"
                                          << controller_->task().name << "' at "
                                          << 1.0 / controller_->period() << " Hz; joints "
                                          << joinNames(contents.joint_names) << "; actuators "
                                          << joinNames(controller_->task().actuators)
                                          << baseStateSummary());
}

std::string PolicyRos::baseStateSummary() const {
  const BaseStateNeeds& needs = controller_->baseNeeds();
  if (!needs.odometry && !needs.imu) return "";
  std::string topics;
  if (needs.odometry) topics += " " + odometry_subscriber_.getTopic() + " (nav_msgs/Odometry)";
  if (needs.imu) topics += " " + imu_subscriber_.getTopic() + " (sensor_msgs/Imu)";
  return "; base state from" + topics + ": " + needs.description;
}

void PolicyRos::subscribeBaseState() {
  // Handled like joint states (~inline_joint_states): either may complete a state.
  const auto configure = [this](ros::SubscribeOptions* options) {
    options->transport_hints = ros::TransportHints().tcpNoDelay();
    if (settings_.inline_joint_states) {
      options->callback_queue = &inline_queue_;
      options->allow_concurrent_callbacks = true;
    }
  };
  const BaseStateNeeds& needs = controller_->baseNeeds();
  if (needs.odometry && !odometry_subscriber_) {
    ros::SubscribeOptions options;
    options.initByFullCallbackType<const nav_msgs::Odometry::ConstPtr&>(
        settings_.odometry_topic, 10,
        [this](const nav_msgs::Odometry::ConstPtr& msg) { onOdometry(msg); });
    configure(&options);
    odometry_subscriber_ = node_.subscribe(options);
  }
  if (needs.imu && !imu_subscriber_) {
    ros::SubscribeOptions options;
    options.initByFullCallbackType<const sensor_msgs::Imu::ConstPtr&>(
        settings_.imu_topic, 10, [this](const sensor_msgs::Imu::ConstPtr& msg) { onImu(msg); });
    configure(&options);
    imu_subscriber_ = node_.subscribe(options);
  }
  // A policy's observation fixes which base messages count; a new policy starts afresh.
  // The command answers a joint state with the base state of the same instant: a base
  // message stamped up to ~base_state_max_lag before it (default half a period).
  const double lag = settings_.base_state_max_lag > 0.0 ? settings_.base_state_max_lag
                                                         : 0.5 * controller_->period();
  base_sync_ = BaseStateSync(needs, "nav_msgs/Odometry on " + odometry_subscriber_.getTopic(),
                             "sensor_msgs/Imu on " + imu_subscriber_.getTopic(), lag,
                             settings_.watchdog_timeout);
  pending_joint_state_.reset();
}

void PolicyRos::onPolicy(const PolicyParams::ConstPtr& msg) {
  // Parsing the task and building the network happen before the joint-state mutex is
  // taken: the control loop only waits for the swap.
  std::unique_ptr<PolicyController> controller;
  std::string rejection;
  try {
    controller = std::make_unique<PolicyController>(fromMsg(*msg), controllerSettings());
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

double PolicyRos::rosNow() { return ros::Time::now().toSec(); }

double PolicyRos::stampOf(const std_msgs::Header& header) {
  return header.stamp.isZero() ? rosNow() : header.stamp.toSec();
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
  if (!base_sync_.active()) {
    answer(*msg);
    return;
  }
  // Kept until the base state of its instant arrives (on its own connection, it may come
  // just after), for at most watchdog_timeout.
  pending_joint_state_ = msg;
  const double received = rosNow();
  base_sync_.hold(msg->header.stamp.toSec(), received == 0.0 ? stampOf(msg->header) : received);
  answerPending();
  if (!base_sync_.pending()) return;
  const std::string stale = base_sync_.stale(rosNow());
  if (stale.empty()) return;
  if (base_sync_.waitingForFirst()) {
    ROS_WARN_STREAM_THROTTLE_NAMED(5.0, "controller", "controller: joint state waits: " << stale);
    return;
  }
  ++rejected_joint_states_;
  last_rejection_ = "joint state: " + stale;
  ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, "controller",
                                  "controller: joint state not used: " << stale
                                      << "; no command from it (the watchdog commands zero effort)");
}

void PolicyRos::answerPending() {
  if (!pending_joint_state_) return;
  const bool ready = base_sync_.takeReady(rosNow());
  if (!base_sync_.pending()) {
    const sensor_msgs::JointState::ConstPtr msg = std::move(pending_joint_state_);
    pending_joint_state_.reset();
    if (ready) answer(*msg);
  }
}

void PolicyRos::onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!controller_ || !controller_->baseNeeds().odometry) return;
  const bool orientation = orientation_source_ == BaseOrientationSource::kOdometry;
  try {
    baseStateFromOdometry(*msg, orientation, &base_inputs_);
  } catch (const std::exception& error) {
    onBadBaseState("nav_msgs/Odometry on " + odometry_subscriber_.getTopic(), error.what());
    return;
  }
  const double stamp = stampOf(msg->header);
  const double received = rosNow();
  base_sync_.odometryReceived(stamp, received == 0.0 ? stamp : received);
  answerPending();
}

void PolicyRos::onImu(const sensor_msgs::Imu::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!controller_ || !controller_->baseNeeds().imu) return;
  try {
    baseStateFromImu(*msg, &base_inputs_);
  } catch (const std::exception& error) {
    onBadBaseState("sensor_msgs/Imu on " + imu_subscriber_.getTopic(), error.what());
    return;
  }
  const double stamp = stampOf(msg->header);
  const double received = rosNow();
  base_sync_.imuReceived(stamp, received == 0.0 ? stamp : received);
  answerPending();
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
  const ros::Time now = ros::Time::now();
  const ros::Time stamp_time = msg.header.stamp.isZero() ? now : msg.header.stamp;
  PolicyController::Answer result;
  try {
    result = controller_->answer(msg.name, msg.position, msg.velocity, stamp_time.toSec(),
                                 base_inputs_);
  } catch (const std::exception& error) {
    ++rejected_joint_states_;
    last_rejection_ = std::string("joint state: ") + error.what();
    ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, "controller",
                                    "controller: joint state rejected: " << error.what());
    return;
  }
  // Under /use_sim_time the clock reads 0 until the first /clock message: age from the stamp.
  last_good_state_ = now.isZero() ? stamp_time : now;
  have_good_state_ = true;
  if (stale_) {
    ROS_INFO_STREAM_NAMED("controller", "controller: joint states arriving, controlling");
    stale_ = false;
  }
  if (result == PolicyController::Answer::kDecimated) return;
  if (result == PolicyController::Answer::kNonFinite) {
    ++non_finite_actions_;
    ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, "controller",
                                    "controller: the policy's action is not finite; no command");
    return;
  }
  ++commands_;
  publishCommand();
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
                                            << (controller_->task().action_mode == ActionMode::kPosition
                                                    ? " (position mode: action 0, the default pose)"
                                                    : ""));
    stale_ = true;
  }
  controller_->commandZero();
  ++zero_commands_;
  publishCommand();
}

void PolicyRos::publishCommand() {
  // A new message each time, published by pointer: a subscriber in this process gets
  // this object (no serialisation), and may keep it.
  auto command = boost::make_shared<std_msgs::Float64MultiArray>();
  command->layout = command_layout_;
  const Eigen::VectorXd& values = controller_->command();
  command->data.assign(values.data(), values.data() + values.size());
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
    const std::string base = joint_states_ > 0 && base_sync_.active() ? base_sync_.stale(rosNow()) : "";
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
  status.add("policy version", controller_ ? controller_->contents().policy_version : 0U);
  status.add("task", controller_ ? controller_->contents().task : std::string());
  status.add("target rate", controller_ ? 1.0 / controller_->period() : 0.0);
  status.add("achieved rate", achieved);
  status.add("watchdog", watchdog);
  std::string base = "not observed";
  if (controller_ && base_sync_.active()) {
    base = base_sync_.stale(rosNow());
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
