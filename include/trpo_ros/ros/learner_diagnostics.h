#pragma once
/// @file learner_diagnostics.h
/// LearnerDiagnostics: the learner's status on /diagnostics (diagnostic_updater), one
/// diagnostic_msgs/DiagnosticStatus named "learner: training" (the node name, without its leading slash) every
/// ~diagnostic_period seconds (default 1, wall time), with the keys
///   iteration, policy version, environment steps, last mean return,
///   last iteration sampling seconds, last iteration update seconds,
///   last update (wall clock, ISO 8601 UTC; "never"), seconds since last update,
///   workers answering (workers whose batches made the last completed gathering),
///   workers registered (publishers on trajectories), consecutive failed iterations,
///   max failed iterations, last error.
/// Level: OK while iterations succeed (or none was tried yet), WARN after a failed
/// iteration until one succeeds, ERROR once the learner gave up (auto training stopped
/// after ~max_failed_iterations consecutive failures).
///
/// Thread-safe: the learner reports from any thread; publishing runs on a callback queue
/// and spinner of its own, so it goes on while an iteration holds the learner busy.

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <trpo_ros/TrainingStats.h>

namespace trpo_ros {

/// The learner's diagnostics publisher.
class LearnerDiagnostics {
 public:
  /// @param registered_workers  the number of publishers on the trajectories topic
  /// @param max_failed_iterations  the learner's ~max_failed_iterations (shown as is)
  LearnerDiagnostics(ros::NodeHandle node, ros::NodeHandle private_node,
                     std::function<std::uint32_t()> registered_workers,
                     int max_failed_iterations);
  ~LearnerDiagnostics();
  LearnerDiagnostics(const LearnerDiagnostics&) = delete;
  LearnerDiagnostics& operator=(const LearnerDiagnostics&) = delete;

  /// The trainer's counters before any iteration of this run (a resumed checkpoint's).
  void start(std::uint64_t iteration, std::uint32_t policy_version, std::uint64_t env_steps);
  /// An iteration succeeded with `stats`, from batches of `workers_answering` workers.
  void iterationDone(const TrainingStats& stats, std::uint64_t workers_answering);
  /// An iteration failed with `error`, the `consecutive`-th failure in a row.
  void iterationFailed(const std::string& error, int consecutive);
  /// The learner stopped training because of `why` (ERROR from now on).
  void gaveUp(const std::string& why);

 private:
  void fill(diagnostic_updater::DiagnosticStatusWrapper& status);

  std::function<std::uint32_t()> registered_workers_;
  int max_failed_iterations_;

  std::mutex mutex_;  ///< guards the fields below
  std::uint64_t iteration_ = 0;
  std::uint32_t policy_version_ = 0;
  std::uint64_t env_steps_ = 0;
  double mean_return_ = 0.0;
  double sampling_seconds_ = 0.0;
  double update_seconds_ = 0.0;
  bool updated_ = false;
  ros::WallTime last_update_;
  std::uint64_t workers_answering_ = 0;
  int consecutive_failures_ = 0;
  std::string last_error_;
  std::string gave_up_;

  ros::CallbackQueue queue_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::WallTimer timer_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
};

}  // namespace trpo_ros
