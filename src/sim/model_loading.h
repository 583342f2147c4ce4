#pragma once
/// @file model_loading.h
/// Internal to the Environment (environment*.cpp): a task's MuJoCo model from its model
/// file, MJCF or URDF, with the actuators a task file declares added (a URDF has none),
/// and the model's names for error messages.

#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "trpo_ros/sim/task.h"

namespace trpo_ros {

/// Loads task.model_file and adds task.declared_actuators as <motor>s: MuJoCo loads the
/// URDF, the model is saved as MJCF (mj_saveLastXML) into a private temporary folder with
/// its asset folders made absolute, the motors are added, and that is loaded. The caller
/// owns the model (mj_deleteModel).
/// @throws ModelError for a file that cannot be read or loaded (with MuJoCo's message);
///         TaskFileError for declared actuators on a model that has its own, or on a joint
///         that is not one of its hinge or slide joints.
mjModel* loadTaskModel(const Task& task);

/// Names of every named model object of `type` (mjOBJ_*), `count` of them, in id order.
std::vector<std::string> modelObjectNames(const mjModel* model, int type, int count);
/// The names joined by ", ", or "(none)" for a model that has none.
std::string namesOrNone(const std::vector<std::string>& names);
/// "free", "ball", "slide", "hinge" (mjtJoint).
const char* jointTypeName(int type);

}  // namespace trpo_ros
