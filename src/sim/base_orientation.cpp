#include "trpo_ros/sim/base_orientation.h"

#include <algorithm>
#include <cmath>

#include <mujoco/mujoco.h>

namespace trpo_ros {

void setBaseOrientation(const Eigen::Ref<const Eigen::Vector4d>& quaternion, TaskInputs* inputs,
                        BaseRotation* rotation) {
  const mjtNum q[4] = {quaternion[0], quaternion[1], quaternion[2], quaternion[3]};
  BaseRotation r;
  mju_quat2Mat(r.data(), q);
  inputs->base_quaternion = canonicalQuaternion(quaternion);
  for (int i = 0; i < 3; ++i) inputs->base_gravity[i] = -r(2, i);
  inputs->base_tilt = std::acos(std::clamp(r(2, 2), -1.0, 1.0));
  if (rotation) *rotation = r;
}

}  // namespace trpo_ros
