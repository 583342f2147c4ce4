#include "trpo_ros/ros/command_units.h"

namespace trpo_ros {

std_msgs::MultiArrayLayout commandLayout(const std::vector<std::string>& actuators) {
  std_msgs::MultiArrayLayout layout;
  layout.dim.resize(1);
  for (std::size_t i = 0; i < actuators.size(); ++i) {
    layout.dim[0].label += (i ? "," : "") + actuators[i];
  }
  layout.dim[0].size = static_cast<std::uint32_t>(actuators.size());
  layout.dim[0].stride = static_cast<std::uint32_t>(actuators.size());
  return layout;
}

}  // namespace trpo_ros
