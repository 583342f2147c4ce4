#include "trpo_ros/ros/train_action_server.h"

#include <sstream>
#include <utility>

namespace trpo_ros {
namespace {
constexpr char kLog[] = "learner";
}  // namespace

TrainActionServer::TrainActionServer(ros::NodeHandle node, const std::string& name,
                                     IterationFunction iterate, std::string policy_path,
                                     std::string checkpoint_path)
    : iterate_(std::move(iterate)),
      policy_path_(std::move(policy_path)),
      checkpoint_path_(std::move(checkpoint_path)) {
  node.setCallbackQueue(&queue_);
  server_ = std::make_unique<actionlib::SimpleActionServer<TrainAction>>(
      node, name, [this](const TrainGoalConstPtr& goal) { execute(goal); }, false);
  spinner_ = std::make_unique<ros::AsyncSpinner>(1, &queue_);
  spinner_->start();
  server_->start();
  ROS_INFO_STREAM_NAMED(kLog, "learner: action " << node.resolveName(name)
                                                 << " (trpo_ros/Train) ready");
}

TrainActionServer::~TrainActionServer() {
  // shutdown() joins actionlib's execute thread: a running goal ends at its next
  // iteration, which fails at once while the learner stops.
  server_->shutdown();
  spinner_->stop();
}

void TrainActionServer::execute(const TrainGoalConstPtr& goal) {
  TrainResult result;
  result.policy_path = policy_path_;
  result.checkpoint_path = checkpoint_path_;
  if (goal->iterations == 0) {
    result.message = "goal rejected: iterations must be >= 1";
    ROS_ERROR_STREAM_NAMED(kLog, "learner: train action: " << result.message);
    server_->setAborted(result, result.message);
    return;
  }
  ROS_INFO_STREAM_NAMED(kLog, "learner: train action: goal of " << goal->iterations
                                                                << " iterations");
  for (std::uint32_t i = 0; i < goal->iterations; ++i) {
    if (server_->isPreemptRequested() || !ros::ok()) {
      std::ostringstream message;
      message << "cancelled after " << result.iterations_done << " of " << goal->iterations
              << " iterations";
      if (result.iterations_done > 0) {
        message << "; policy version " << result.stats.policy_version << " saved";
      }
      result.message = message.str();
      ROS_INFO_STREAM_NAMED(kLog, "learner: train action: " << result.message);
      server_->setPreempted(result, result.message);
      return;
    }
    TrainingStats stats;
    std::string error;
    if (!iterate_(i + 1 < goal->iterations, &stats, &error)) {
      result.message = "iteration " + std::to_string(i + 1) + " of " +
                       std::to_string(goal->iterations) + " failed: " + error;
      ROS_ERROR_STREAM_NAMED(kLog, "learner: train action: " << result.message);
      server_->setAborted(result, result.message);
      return;
    }
    result.stats = stats;
    ++result.iterations_done;
    TrainFeedback feedback;
    feedback.stats = stats;
    feedback.iterations_done = result.iterations_done;
    server_->publishFeedback(feedback);
  }
  std::ostringstream message;
  message << goal->iterations << " iterations done: policy version "
          << result.stats.policy_version << ", mean return " << result.stats.mean_return;
  result.success = true;
  result.message = message.str();
  server_->setSucceeded(result, result.message);
}

}  // namespace trpo_ros
