// learner_node: the TRPO learner of the training graph (trpo_ros/ros/learner_ros.h).
#include <ros/ros.h>

#include "trpo_ros/ros/learner_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "learner");
  // Held outside the try: when the last NodeHandle goes, roscpp shuts down and the
  // fatal message below would never be printed.
  ros::NodeHandle node, private_node("~");
  try {
    trpo_ros::LearnerRos learner(node, private_node);
    // Two threads: ~save_policy is served while an ~update call runs.
    ros::MultiThreadedSpinner spinner(2);
    spinner.spin();
  } catch (const std::exception& error) {
    ROS_FATAL_STREAM_NAMED("learner", "learner: " << error.what());
    return 1;
  }
  return 0;
}
