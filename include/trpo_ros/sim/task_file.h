#pragma once
/// @file task_file.h
/// Reads a task file (YAML, format in config/tasks.md) into a Task. Everything that can
/// be checked without the model is checked here: types, required and unknown keys, ranges,
/// non-finite numbers, units, the model file's existence. Names are checked against the
/// model when an Environment binds the task (environment.h), with the same kind of message.

#include <stdexcept>
#include <string>

#include "trpo_ros/sim/task.h"

namespace trpo_ros {

/// A task file that cannot be used. The message names the file, the key (e.g.
/// "observation[1].joints[2]") and what is wrong, with the valid choices where there are
/// some.
class TaskFileError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Reads and checks a task file. The model path is resolved relative to the file's folder.
/// @throws TaskFileError on any problem.
Task loadTaskFile(const std::string& path);

/// Same from YAML text; `path` names it in messages and anchors the relative model path.
/// With require_model false the model file is not looked for: a controller reads a policy
/// file's task definition on a robot without the simulator's models.
Task parseTaskFile(const std::string& text, const std::string& path, bool require_model = true);

/// The task a (name, file) pair selects: the file when `task_file` is not empty, else
/// <task_directory>/<name>.yaml (empty directory: defaultTaskDirectory()).
/// @throws std::invalid_argument for an unknown name; TaskFileError for a bad file.
Task resolveTask(const std::string& name, const std::string& task_file,
                 const std::string& task_directory = "");

}  // namespace trpo_ros
