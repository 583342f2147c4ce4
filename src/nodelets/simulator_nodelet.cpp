// trpo_ros/SimulatorNodelet: simulator_node's SimulatorRos (trpo_ros/ros/simulator_ros.h)
// as a nodelet. The simulation loop needs a thread of its own (it paces the steps and
// waits for commands in lockstep), so the nodelet gives SimulatorRos a callback queue of
// its own and runs spin() on a thread; unloading the nodelet stops it.
#include <memory>
#include <thread>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/callback_queue.h>

#include "trpo_ros/ros/simulator_ros.h"

namespace trpo_ros {

/// The simulator node as a nodelet; same parameters, topics, services and diagnostics.
class SimulatorNodelet : public nodelet::Nodelet {
 public:
  ~SimulatorNodelet() override {
    if (simulator_) simulator_->stop();
    if (thread_.joinable()) thread_.join();
  }

 private:
  void onInit() override {
    ros::NodeHandle node(getNodeHandle());
    ros::NodeHandle private_node(getPrivateNodeHandle());
    node.setCallbackQueue(&queue_);
    private_node.setCallbackQueue(&queue_);
    simulator_ = std::make_unique<SimulatorRos>(node, private_node);
    thread_ = std::thread([this] {
      try {
        simulator_->spin();
      } catch (const std::exception& error) {
        NODELET_FATAL_STREAM("simulator: " << error.what());
      }
    });
  }

  ros::CallbackQueue queue_;
  std::unique_ptr<SimulatorRos> simulator_;
  std::thread thread_;
};

}  // namespace trpo_ros

PLUGINLIB_EXPORT_CLASS(trpo_ros::SimulatorNodelet, nodelet::Nodelet)
