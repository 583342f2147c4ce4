#pragma once
/// @file base_orientation.h
/// The base orientation a task observes (TaskInputs), from the base's unit quaternion
/// q = (w, x, y, z) with R(q) its rotation, base to world:
///   base_gravity = R^T (0, 0, -1)  (gravity's direction in the base frame)
///   base_tilt    = acos(R_zz)      (rad between the base's z axis and the world's)
/// One routine for the simulation (Environment) and a deployed controller (base_state.h),
/// through MuJoCo's mju_quat2Mat, so a deployed observation equals the simulated one to
/// the last bit.

#include <Eigen/Core>

#include "trpo_ros/sim/task.h"

namespace trpo_ros {

/// R(q), row-major as MuJoCo's.
using BaseRotation = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

/// Sets inputs->base_quaternion (in canonical sign, canonicalQuaternion: q and -q read
/// the same), base_gravity and base_tilt from the unit quaternion `quaternion`
/// (w, x, y, z); *rotation (if given) is R(q).
void setBaseOrientation(const Eigen::Ref<const Eigen::Vector4d>& quaternion, TaskInputs* inputs,
                        BaseRotation* rotation = nullptr);

}  // namespace trpo_ros
