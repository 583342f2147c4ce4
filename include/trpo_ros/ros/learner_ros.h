#pragma once
/// @file learner_ros.h
/// LearnerRos (`learner_node`, default name /learner): the ROS node around the learner
/// core (learner.h: collection, update, run folder, all or nothing per iteration).
///  - publishes the policy on `policy` (trpo_ros/PolicyParams, latched), requests on
///    `~sample_request` (trpo_ros/SampleRequest, latched: batch_collector.h has the
///    protocol) and each iteration's trpo_ros/TrainingStats on `~stats`;
///  - receives trpo_ros/TrajectoryBatch on `trajectories` on its own callback queue and
///    spinner, so that services and training never block it; a batch of another task,
///    shape or mode is rejected with the worker named;
///  - services `~update` (trpo_ros/Update: run N iterations now) and `~save_policy`
///    (trpo_ros/SavePolicy: write the current policy file anywhere); action `~train`
///    (trpo_ros/Train, train_action_server.h); /diagnostics (learner_diagnostics.h);
///  - with ~auto, trains until ~iterations are done, then shuts down; after
///    ~max_failed_iterations consecutive failures it stops with an error naming the
///    last cause, and failed() is true (the node exits with status 1).
/// Settings are read once (LearnerSettings, learner.h). No exception leaves a callback,
/// a service or the training thread: failures are logged and answered.

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <trpo_ros/SavePolicy.h>
#include <trpo_ros/TrainingStats.h>
#include <trpo_ros/TrajectoryBatch.h>
#include <trpo_ros/Update.h>

#include "trpo_ros/ros/batch_conversions.h"
#include "trpo_ros/ros/learner_diagnostics.h"
#include "trpo_ros/ros/train_action_server.h"
#include "trpo_ros/sim/learner.h"

namespace trpo_ros {

class LearnerRos {
 public:
  /// Reads the settings, builds (or resumes) the learner, publishes the current policy,
  /// starts the batch spinner and, with ~auto, the training thread.
  /// @throws std::invalid_argument (ModelError, CheckpointError, FileError) on bad
  ///         settings or an unusable output folder.
  LearnerRos(ros::NodeHandle node, ros::NodeHandle private_node);
  /// Stops the training thread and the spinner.
  ~LearnerRos();
  LearnerRos(const LearnerRos&) = delete;
  LearnerRos& operator=(const LearnerRos&) = delete;

  const LearnerSettings& settings() const { return learner_->settings(); }

  /// Learner::runIteration, then the stats published and logged.
  bool runIteration(bool another, TrainingStats* stats, std::string* error);

  /// True once auto training gave up after ~max_failed_iterations failures.
  bool failed() const { return gave_up_; }

 private:
  static LearnerSettings readSettings(const ros::NodeHandle& private_node);
  void logSettings() const;

  void onTrajectories(const TrajectoryBatch::ConstPtr& msg);
  /// The batch of `msg` once it is of this task, shape and mode. @throws std::invalid_argument.
  ExperienceBatch convert(const TrajectoryBatch& msg) const;
  bool onUpdate(Update::Request& request, Update::Response& response);
  bool update(const Update::Request& request, Update::Response& response);
  bool onSavePolicy(SavePolicy::Request& request, SavePolicy::Response& response);
  void autoTrain();
  /// runIteration, counted for diagnostics and ~max_failed_iterations.
  bool iterate(bool another, TrainingStats* stats, std::string* error);

  ros::Publisher policy_publisher_;
  ros::Publisher request_publisher_;
  ros::Publisher stats_publisher_;
  ros::Subscriber trajectory_subscriber_;  ///< set after learner_: its count reads 0 before
  std::unique_ptr<Learner> learner_;
  BatchShape shape_;

  std::thread auto_thread_;
  std::atomic<bool> stopping_{false};
  std::mutex failures_mutex_;
  int consecutive_failures_ = 0;  ///< failed iterations since the last success (failures_mutex_)
  std::atomic<bool> gave_up_{false};

  ros::CallbackQueue trajectory_queue_;
  std::unique_ptr<ros::AsyncSpinner> trajectory_spinner_;
  ros::ServiceServer update_service_;
  ros::ServiceServer save_policy_service_;
  std::unique_ptr<LearnerDiagnostics> diagnostics_;
  std::unique_ptr<TrainActionServer> train_action_;
};

}  // namespace trpo_ros
