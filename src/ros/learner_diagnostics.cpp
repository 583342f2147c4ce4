#include "trpo_ros/ros/learner_diagnostics.h"

#include <cmath>
#include <ctime>
#include <utility>

#include <diagnostic_msgs/DiagnosticStatus.h>

namespace trpo_ros {
namespace {

// Wall clock as 2026-01-31T12:34:56Z.
std::string isoTime(const ros::WallTime& time) {
  const std::time_t seconds = static_cast<std::time_t>(time.sec);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

}  // namespace

LearnerDiagnostics::LearnerDiagnostics(ros::NodeHandle node, ros::NodeHandle private_node,
                                       std::function<std::uint32_t()> registered_workers,
                                       int max_failed_iterations)
    : registered_workers_(std::move(registered_workers)),
      max_failed_iterations_(max_failed_iterations) {
  node.setCallbackQueue(&queue_);
  private_node.setCallbackQueue(&queue_);
  updater_ = std::make_unique<diagnostic_updater::Updater>(node, private_node);
  updater_->setHardwareID("none");
  updater_->add("training", this, &LearnerDiagnostics::fill);
  double period = 1.0;
  private_node.getParam("diagnostic_period", period);
  if (!(period > 0.0) || !std::isfinite(period)) period = 1.0;
  // Wall time: a learner under /use_sim_time still reports while no /clock runs.
  timer_ = node.createWallTimer(ros::WallDuration(period),
                                [this](const ros::WallTimerEvent&) { updater_->force_update(); });
  spinner_ = std::make_unique<ros::AsyncSpinner>(1, &queue_);
  spinner_->start();
}

LearnerDiagnostics::~LearnerDiagnostics() {
  spinner_->stop();
  timer_.stop();
}

void LearnerDiagnostics::start(std::uint64_t iteration, std::uint32_t policy_version,
                               std::uint64_t env_steps) {
  std::lock_guard<std::mutex> lock(mutex_);
  iteration_ = iteration;
  policy_version_ = policy_version;
  env_steps_ = env_steps;
}

void LearnerDiagnostics::iterationDone(const TrainingStats& stats,
                                       std::uint64_t workers_answering) {
  std::lock_guard<std::mutex> lock(mutex_);
  iteration_ = stats.iteration;
  policy_version_ = stats.policy_version;
  env_steps_ = stats.env_steps;
  mean_return_ = stats.mean_return;
  sampling_seconds_ = stats.sampling_seconds;
  update_seconds_ = stats.update_seconds;
  updated_ = true;
  last_update_ = ros::WallTime::now();
  workers_answering_ = workers_answering;
  consecutive_failures_ = 0;
}

void LearnerDiagnostics::iterationFailed(const std::string& error, int consecutive) {
  std::lock_guard<std::mutex> lock(mutex_);
  last_error_ = error;
  consecutive_failures_ = consecutive;
}

void LearnerDiagnostics::gaveUp(const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    gave_up_ = why;
  }
  updater_->force_update();  // the last word before the node shuts down
}

void LearnerDiagnostics::fill(diagnostic_updater::DiagnosticStatusWrapper& status) {
  const std::uint32_t registered = registered_workers_();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!gave_up_.empty()) {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "stopped: " + gave_up_);
  } else if (consecutive_failures_ > 0) {
    status.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "%d failed iteration(s) in a row: %s",
                    consecutive_failures_, last_error_.c_str());
  } else if (updated_) {
    status.summaryf(diagnostic_msgs::DiagnosticStatus::OK, "training: iteration %lu",
                    static_cast<unsigned long>(iteration_));
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "no iteration run yet");
  }
  status.add("iteration", iteration_);
  status.add("policy version", policy_version_);
  status.add("environment steps", env_steps_);
  status.add("last mean return", mean_return_);
  status.add("last iteration sampling seconds", sampling_seconds_);
  status.add("last iteration update seconds", update_seconds_);
  status.add("last update", updated_ ? isoTime(last_update_) : std::string("never"));
  status.add("seconds since last update",
             updated_ ? (ros::WallTime::now() - last_update_).toSec() : -1.0);
  status.add("workers answering", workers_answering_);
  status.add("workers registered", registered);
  status.add("consecutive failed iterations", consecutive_failures_);
  status.add("max failed iterations", max_failed_iterations_);
  status.add("last error", last_error_);
}

}  // namespace trpo_ros
