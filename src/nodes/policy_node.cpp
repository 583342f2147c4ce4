// policy_node: a trained policy as a controller (trpo_ros/ros/policy_ros.h).
#include <ros/ros.h>

#include "trpo_ros/ros/policy_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "controller");
  // Held outside the try: when the last NodeHandle goes, roscpp shuts down and the
  // fatal message below would never be printed.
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
