// policy_node: a trained policy as a controller (trpo_ros/ros/policy_ros.h).
#include <ros/ros.h>

#include "trpo_ros/ros/policy_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "controller");
  try {
    trpo_ros::PolicyRos controller(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const std::exception& error) {
    ROS_FATAL_STREAM_NAMED("controller", "controller: " << error.what());
    return 1;
  }
  return 0;
}
