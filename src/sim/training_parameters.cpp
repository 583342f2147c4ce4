#include "trpo_ros/sim/training_parameters.h"

namespace trpo_ros {

const std::vector<std::string>& transportParameterNames() {
  static const std::vector<std::string> names = {
      "timeout", "max_request_steps", "workers", "output", "auto",
      "mode",    "task",              "seed",    "task_file",
      "task_directory"};
  return names;
}

}  // namespace trpo_ros
