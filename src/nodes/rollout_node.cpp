// rollout_node: a rollout worker sampling batches for the learner (trpo_ros/ros/rollout_ros.h).
#include <ros/ros.h>

#include "trpo_ros/ros/rollout_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "rollout_0");
  try {
    trpo_ros::RolloutRos worker(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const std::exception& error) {
    ROS_FATAL_STREAM_NAMED("rollout", ros::this_node::getName() << ": " << error.what());
    return 1;
  }
  return 0;
}
