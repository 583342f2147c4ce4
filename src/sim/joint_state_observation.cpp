#include "trpo_ros/sim/joint_state_observation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace trpo_ros {

void observeJointState(const std::vector<std::string>& names,
                       const std::vector<double>& positions,
                       const std::vector<double>& velocities, const Task& task,
                       const std::vector<std::string>& known_joints,
                       bool ignore_extra_joints, const TaskInputs& base,
                       JointStateBinding* cache, Eigen::VectorXd* observation) {
  const std::size_t joints = names.size();
  if (positions.size() != joints || velocities.size() != joints) {
    throw std::invalid_argument(std::to_string(joints) + " joint names but " +
                            std::to_string(positions.size()) + " positions and " +
                            std::to_string(velocities.size()) + " velocities");
  }
  // Never bound yet, an empty name list included: before the fuzzer found it, a first
  // joint state without names skipped the binding and read past an empty index list.
  if (!cache->bound || names != cache->names) {
    cache->bound = false;
    if (!ignore_extra_joints) {
      for (const std::string& name : names) {
        if (std::find(known_joints.begin(), known_joints.end(), name) == known_joints.end()) {
          throw std::invalid_argument("unknown joint '" + name + "' (the policy reads " +
                                  joinNames(known_joints) + ")");
        }
      }
    }
    for (const ObservationEntry& entry : task.observation) {
      if (entry.quantity == Quantity::kContactForce) {
        throw std::invalid_argument("task '" + task.name + "' observes contact forces (" +
                                entry.key + "), which a joint state lacks");
      }
    }
    JointBinding binding = task.bind(names);
    cache->binding = std::move(binding);
    cache->names = names;
    cache->bound = true;
  }
  observation->resize(task.observationSize());
  TaskInputs inputs = base;
  inputs.joint_positions = positions.data();
  inputs.joint_velocities = velocities.data();
  inputs.contact_forces = nullptr;
  inputs.observation = nullptr;
  task.observe(cache->binding, inputs, *observation);
  for (Eigen::Index i = 0; i < observation->size(); ++i) {
    if (!std::isfinite((*observation)(i))) {
      const ObservationEntry& entry = task.observation[static_cast<std::size_t>(i)];
      if (isBaseQuantity(entry.quantity)) {
        throw std::invalid_argument("base state entry " + entry.key + " is not finite");
      }
      throw std::invalid_argument(
          std::string(entry.quantity == Quantity::kJointPosition ? "position" : "velocity") +
          " of joint '" + entry.name + "' is not finite");
    }
  }
}

}  // namespace trpo_ros
