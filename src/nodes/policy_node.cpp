// policy_node: a trained policy as a controller (trpo_ros/ros/policy_ros.h).
#include <ros/ros.h>

#include "trpo_ros/ros/policy_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "controller");
  // The node handles outlive the try block: destroying the last one shuts roscpp
  // down, and rosconsole with it, which would swallow the fatal message below.
  ros::NodeHandle node, private_node("~");
  try {
    trpo_ros::PolicyRos controller(node, private_node);
    ros::spin();
  } catch (const std::exception& error) {
    ROS_FATAL_STREAM_NAMED("controller", "controller: " << error.what());
    return 1;
  }
  return 0;
}
