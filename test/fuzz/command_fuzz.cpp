// Effort commands (std_msgs/Float64MultiArray on /command) as simulator_node receives
// them: commandFromMsg either throws std::invalid_argument (the held command is kept)
// or gives a finite control vector that steps the simulation.
#include <cstdint>

#include "fuzz_input.h"
#include "trpo_ros/ros/control_conversions.h"
#include "trpo_ros/sim/environment.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trpo_ros;
  static Environment* environment = [] {
    EnvironmentSettings settings;
    settings.task = "walker2d";
    return new Environment(settings);
  }();
  fuzz::FuzzInput in(data, size);
  std_msgs::Float64MultiArray msg;
  const std::size_t dims = in.u8() % 3;
  for (std::size_t d = 0; d < dims; ++d) {
    std_msgs::MultiArrayDimension dim;
    dim.label = in.text({"actuators"});
    dim.size = in.u32();
    dim.stride = in.u32();
    msg.layout.dim.push_back(dim);
  }
  msg.layout.data_offset = in.u32();
  msg.data = in.doubles(static_cast<std::size_t>(environment->controlSize()));
  Eigen::VectorXd command = Eigen::VectorXd::Constant(environment->controlSize(), 0.25);
  const Eigen::VectorXd held = command;
  try {
    commandFromMsg(msg, environment->actuatorNames(), &command);
  } catch (const std::invalid_argument&) {
    if (command != held) __builtin_trap();
    return 0;
  }
  if (!command.allFinite() || command.size() != environment->controlSize()) __builtin_trap();
  if (environment->stepControl(command).done()) environment->reset();
  return 0;
}
