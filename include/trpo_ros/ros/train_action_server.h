#pragma once
/// @file train_action_server.h
/// TrainActionServer: the learner's `~train` action (trpo_ros/Train.action, actionlib).
/// A goal runs `iterations` learner iterations one after the other through the
/// learner's own iteration function (the one ~update calls, serialised with it), sends
/// each iteration's TrainingStats as feedback, and ends with the last stats and the
/// output files. A cancel (preempt) is honoured between iterations: the running
/// iteration finishes and writes its outputs first, so policy.trpo and checkpoint.bin
/// always hold the same, complete iteration. An iteration that fails aborts the goal
/// with its error. A new goal preempts the running one the same way.
///
/// Threads: goals execute on actionlib's own thread, and the goal/cancel topics have
/// their own callback queue and spinner, so a cancel is received while the learner's
/// other callbacks (a long ~update call) are busy.

#include <functional>
#include <memory>
#include <string>

#include <actionlib/server/simple_action_server.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <trpo_ros/TrainAction.h>
#include <trpo_ros/TrainingStats.h>

namespace trpo_ros {

/// The ~train action server of the learner.
class TrainActionServer {
 public:
  /// One iteration: false with *error set if it failed (LearnerRos::runIteration);
  /// `another` says that the goal has more iterations after this one.
  using IterationFunction =
      std::function<bool(bool another, TrainingStats* stats, std::string* error)>;

  /// Serves action `name` (resolved in `node`) and starts taking goals.
  /// @param policy_path, checkpoint_path  the learner's output files ("" if none), for the result
  TrainActionServer(ros::NodeHandle node, const std::string& name, IterationFunction iterate,
                    std::string policy_path, std::string checkpoint_path);
  /// Stops serving; waits for a running goal to end (call it once the learner is
  /// stopping, so that its iterations fail at once).
  ~TrainActionServer();
  TrainActionServer(const TrainActionServer&) = delete;
  TrainActionServer& operator=(const TrainActionServer&) = delete;

 private:
  void execute(const TrainGoalConstPtr& goal);

  IterationFunction iterate_;
  std::string policy_path_;
  std::string checkpoint_path_;
  ros::CallbackQueue queue_;
  std::unique_ptr<actionlib::SimpleActionServer<TrainAction>> server_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
};

}  // namespace trpo_ros
