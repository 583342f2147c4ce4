// simulator_node: a task's MuJoCo simulation as a ROS node (trpo_ros/ros/simulator_ros.h).
#include <ros/ros.h>

#include "trpo_ros/ros/simulator_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "simulator");
  // Held outside the try: when the last NodeHandle goes, roscpp shuts down and the
  // fatal message below would never be printed.
  ros::NodeHandle node, private_node("~");
  try {
    trpo_ros::SimulatorRos simulator(node, private_node);
    simulator.spin();
  } catch (const std::exception& error) {
    ROS_FATAL_STREAM_NAMED("simulator", "simulator: " << error.what());
    return 1;
  }
  return 0;
}
