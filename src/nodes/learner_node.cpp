// learner_node: the TRPO learner of the training graph (trpo_ros/ros/learner_ros.h).
#include <ros/ros.h>

#include "trpo_ros/ros/learner_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "learner");
  // The node handles outlive the try block: destroying the last one shuts roscpp
  // down, and rosconsole with it, which would swallow the fatal message below.
  ros::NodeHandle node, private_node("~");
  try {
    trpo_ros::LearnerRos learner(node, private_node);
    // Two threads: ~save_policy is served while an ~update call runs.
    ros::MultiThreadedSpinner spinner(2);
    spinner.spin();
    // Auto training that gave up after ~max_failed_iterations failures is a failed run.
    if (learner.failed()) return 1;
  } catch (const std::exception& error) {
    ROS_FATAL_STREAM_NAMED("learner", "learner: " << error.what());
    return 1;
  }
  return 0;
}
