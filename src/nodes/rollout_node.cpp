// rollout_node: a rollout worker sampling batches for the learner (trpo_ros/ros/rollout_ros.h).
#include <ros/ros.h>

#include "trpo_ros/ros/rollout_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "rollout_0");
  // Held outside the try: when the last NodeHandle goes, roscpp shuts down and the
  // fatal message below would never be printed.
  ros::NodeHandle node, private_node("~");
  try {
    trpo_ros::RolloutRos worker(node, private_node);
    ros::spin();
  } catch (const std::exception& error) {
    ROS_FATAL_STREAM_NAMED("rollout", ros::this_node::getName() << ": " << error.what());
    return 1;
  }
  return 0;
}
