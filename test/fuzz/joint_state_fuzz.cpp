// Joint states (sensor_msgs/JointState on /joint_states) as policy_node receives them:
// observationFromJointState either throws std::invalid_argument or gives the finite
// observation the policy then acts on; the binding cache never goes stale.
#include <cstdint>

#include "fuzz_input.h"
#include "trpo_ros/ros/control_conversions.h"
#include "trpo_ros/sim/task.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trpo_ros;
  static const Task task = makeTask("hopper");
  static const std::vector<std::string> joints = task.observationJoints();
  std::vector<std::string> names = joints;
  names.push_back("extra_joint");
  fuzz::FuzzInput in(data, size);
  const bool ignore_extra = in.u8() & 1;
  JointStateBinding cache;
  // Two messages through one cache: the second may reorder or rename joints.
  for (int round = 0; round < 2; ++round) {
    sensor_msgs::JointState msg;
    msg.header.seq = in.u32();
    const std::size_t count = in.length(joints.size());
    for (std::size_t i = 0; i < count; ++i) msg.name.push_back(in.text(names));
    msg.position = in.doubles(msg.name.size());
    msg.velocity = in.doubles(msg.name.size());
    msg.effort = in.doubles(0);
    Eigen::VectorXd observation;
    try {
      observationFromJointState(msg, task, joints, ignore_extra, &cache, &observation);
    } catch (const std::invalid_argument&) {
      continue;
    }
    if (observation.size() != task.observationSize() || !observation.allFinite()) __builtin_trap();
    // The cached binding must give what a fresh one gives.
    JointStateBinding fresh;
    Eigen::VectorXd again;
    observationFromJointState(msg, task, joints, ignore_extra, &fresh, &again);
    if ((observation.array() != again.array()).any()) __builtin_trap();
  }
  return 0;
}
