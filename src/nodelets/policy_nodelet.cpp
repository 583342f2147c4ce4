// trpo_ros/PolicyNodelet: policy_node's PolicyRos (trpo_ros/ros/policy_ros.h) as a
// nodelet, so a robot driver in the same nodelet manager exchanges JointState and
// commands with it zero-copy (both published as shared pointers).
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "trpo_ros/ros/policy_ros.h"

namespace trpo_ros {

/// The policy node as a nodelet; same parameters, topics and diagnostics.
class PolicyNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    // The single-threaded handles: the policy's callbacks run one at a time.
    controller_ = std::make_unique<PolicyRos>(getNodeHandle(), getPrivateNodeHandle());
  }

  std::unique_ptr<PolicyRos> controller_;
};

}  // namespace trpo_ros

PLUGINLIB_EXPORT_CLASS(trpo_ros::PolicyNodelet, nodelet::Nodelet)
