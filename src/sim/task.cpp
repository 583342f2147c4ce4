#include "trpo_ros/sim/task.h"

#include <dirent.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "trpo_ros/sim/task_file.h"

#ifndef TRPO_TASK_DIRECTORY
#error "TRPO_TASK_DIRECTORY (the built-in task files' folder) must be defined by the build"
#endif

namespace trpo_ros {

namespace {

void addUnique(const std::string& name, std::vector<std::string>* names) {
  if (!name.empty() && std::find(names->begin(), names->end(), name) == names->end()) {
    names->push_back(name);
  }
}

bool isJointQuantity(Quantity quantity) {
  return quantity == Quantity::kJointPosition || quantity == Quantity::kJointVelocity;
}

int findJoint(const std::vector<std::string>& names, const std::string& joint,
              const std::string& task) {
  const auto it = std::find(names.begin(), names.end(), joint);
  if (it == names.end()) {
    std::ostringstream message;
    message << "task '" << task << "' needs joint '" << joint << "', which is not among the "
            << names.size() << " joints given (";
    for (std::size_t i = 0; i < names.size(); ++i) message << (i ? ", " : "") << names[i];
    message << ")";
    throw std::invalid_argument(message.str());
  }
  return static_cast<int>(it - names.begin());
}

int slotOf(const std::vector<std::string>& names, const std::string& name) {
  return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
}

// The binding index of one entry: joint index, contact slot x 3 + component, or component.
template <class Entry>
int bindEntry(const Entry& entry, const std::vector<std::string>& joint_names, const Task& task) {
  if (isJointQuantity(entry.quantity)) return findJoint(joint_names, entry.name, task.name);
  if (entry.quantity == Quantity::kContactForce) {
    return 3 * slotOf(task.contact_bodies, entry.name) + entry.component;
  }
  return entry.component;
}

inline double valueOf(Quantity quantity, int index, const TaskInputs& in) {
  switch (quantity) {
    case Quantity::kJointPosition: return in.joint_positions[index];
    case Quantity::kJointVelocity: return in.joint_velocities[index];
    case Quantity::kBaseHeight: return in.base_height;
    case Quantity::kBaseQuaternion: return in.base_quaternion[index];
    case Quantity::kBaseQposQuaternion: return in.base_qpos_quaternion[index];
    case Quantity::kBaseGravity: return in.base_gravity[index];
    case Quantity::kBaseLinearVelocity: return in.base_linear_velocity[index];
    case Quantity::kBaseWorldLinearVelocity: return in.base_world_linear_velocity[index];
    case Quantity::kBaseAngularVelocity: return in.base_angular_velocity[index];
    case Quantity::kBaseTilt: return in.base_tilt;
    case Quantity::kContactForce: return in.contact_forces[index];
    case Quantity::kObservation: return in.observation[index];
    case Quantity::kLastAction: return 0.0;  // ObservationHistory writes it
  }
  return 0.0;
}

}  // namespace

std::string observationTypeName(Quantity quantity) {
  switch (quantity) {
    case Quantity::kJointPosition: return "joint_position";
    case Quantity::kJointVelocity: return "joint_velocity";
    case Quantity::kBaseHeight: return "base_height";
    case Quantity::kBaseQuaternion:
    case Quantity::kBaseQposQuaternion:
    case Quantity::kBaseGravity: return "base_orientation";
    case Quantity::kBaseLinearVelocity:
    case Quantity::kBaseWorldLinearVelocity: return "base_linear_velocity";
    case Quantity::kBaseAngularVelocity: return "base_angular_velocity";
    case Quantity::kBaseTilt: return "base_tilt";
    case Quantity::kContactForce: return "contact_force";
    case Quantity::kObservation: return "observation";
    case Quantity::kLastAction: return "last_action";
  }
  return "";
}

bool isBaseQuantity(Quantity quantity) {
  switch (quantity) {
    case Quantity::kBaseHeight:
    case Quantity::kBaseQuaternion:
    case Quantity::kBaseQposQuaternion:
    case Quantity::kBaseGravity:
    case Quantity::kBaseLinearVelocity:
    case Quantity::kBaseWorldLinearVelocity:
    case Quantity::kBaseAngularVelocity:
    case Quantity::kBaseTilt:
      return true;
    default:
      return false;
  }
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

std::string defaultTaskDirectory() {
  // An installed executable (install/lib/trpo_ros/NAME) reads the installed task files,
  // whatever became of the source tree; a devel-space one has none there and reads the
  // source tree's.
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    const std::filesystem::path installed =
        exe.parent_path() / TRPO_SHARE_FROM_BIN / "config" / "tasks";
    if (std::filesystem::is_directory(installed, error)) return installed.lexically_normal().string();
  }
  return TRPO_TASK_DIRECTORY;
}

std::vector<std::string> taskNames(const std::string& task_directory) {
  std::vector<std::string> names;
  DIR* folder = opendir(task_directory.c_str());
  if (folder == nullptr) return names;
  for (dirent* entry = readdir(folder); entry != nullptr; entry = readdir(folder)) {
    const std::string file = entry->d_name;
    const std::string suffix = ".yaml";
    if (file.size() > suffix.size() && file.compare(file.size() - suffix.size(), suffix.size(), suffix) == 0) {
      names.push_back(file.substr(0, file.size() - suffix.size()));
    }
  }
  closedir(folder);
  std::sort(names.begin(), names.end());
  return names;
}

std::string taskFileOf(const std::string& name, const std::string& task_directory) {
  const std::vector<std::string> known = taskNames(task_directory);
  if (std::find(known.begin(), known.end(), name) == known.end()) {
    std::ostringstream message;
    message << "unknown task '" << name << "': no " << name << ".yaml in " << task_directory
            << "; known tasks:";
    for (const std::string& task : known) message << " " << task;
    message << " (or give a task file)";
    throw std::invalid_argument(message.str());
  }
  return task_directory + "/" + name + ".yaml";
}

Task makeTask(const std::string& name, const std::string& task_directory) {
  return loadTaskFile(taskFileOf(name, task_directory));
}

bool Task::readsOnlyJoints() const {
  for (const ObservationEntry& entry : observation) {
    // The last command is the controller's own: no sensor needed.
    if (!isJointQuantity(entry.quantity) && entry.quantity != Quantity::kLastAction) return false;
  }
  for (const HealthyBound& bound : healthy) {
    if (!isJointQuantity(bound.quantity) && bound.quantity != Quantity::kObservation) return false;
  }
  return true;
}

bool Task::hasObservationMemory() const {
  return std::any_of(observation.begin(), observation.end(), [](const ObservationEntry& entry) {
    return entry.lag > 0 || entry.quantity == Quantity::kLastAction;
  });
}

std::vector<std::string> Task::observationJoints() const {
  std::vector<std::string> joints;
  for (const ObservationEntry& entry : observation) {
    if (isJointQuantity(entry.quantity)) addUnique(entry.name, &joints);
  }
  return joints;
}

std::vector<std::string> Task::requiredJoints() const {
  std::vector<std::string> joints = observationJoints();
  for (const HealthyBound& bound : healthy) {
    if (isJointQuantity(bound.quantity)) addUnique(bound.name, &joints);
  }
  for (const RewardTerm& term : reward_terms) addUnique(term.joint, &joints);
  return joints;
}

JointBinding Task::bind(const std::vector<std::string>& joint_names) const {
  JointBinding binding;
  for (const ObservationEntry& entry : observation) {
    binding.observation.push_back(bindEntry(entry, joint_names, *this));
  }
  for (const HealthyBound& bound : healthy) {
    binding.healthy.push_back(bindEntry(bound, joint_names, *this));
  }
  return binding;
}

void Task::observe(const JointBinding& binding, const TaskInputs& inputs,
                   Eigen::Ref<Eigen::VectorXd> out) const {
  for (std::size_t i = 0; i < observation.size(); ++i) {
    const ObservationEntry& entry = observation[i];
    const double value = valueOf(entry.quantity, binding.observation[i], inputs);
    out[static_cast<Eigen::Index>(i)] = std::clamp(value, -entry.clip, entry.clip);
  }
}

void Task::observe(const JointBinding& binding, const TaskInputs& inputs,
                   const Eigen::Ref<const Eigen::VectorXd>& noise,
                   Eigen::Ref<Eigen::VectorXd> out) const {
  for (std::size_t i = 0; i < observation.size(); ++i) {
    const ObservationEntry& entry = observation[i];
    const auto e = static_cast<Eigen::Index>(i);
    const double value = valueOf(entry.quantity, binding.observation[i], inputs) + noise[e];
    out[e] = std::clamp(value, -entry.clip, entry.clip);
  }
}

void Task::observe(const JointBinding& binding, const Eigen::Ref<const Eigen::VectorXd>& positions,
                   const Eigen::Ref<const Eigen::VectorXd>& velocities,
                   Eigen::Ref<Eigen::VectorXd> out) const {
  TaskInputs inputs;
  inputs.joint_positions = positions.data();
  inputs.joint_velocities = velocities.data();
  observe(binding, inputs, out);
}

void Task::observationFromJoints(const std::vector<std::string>& names,
                                 const Eigen::Ref<const Eigen::VectorXd>& positions,
                                 const Eigen::Ref<const Eigen::VectorXd>& velocities,
                                 Eigen::VectorXd* out) const {
  const auto count = static_cast<Eigen::Index>(names.size());
  if (positions.size() != count || velocities.size() != count) {
    std::ostringstream message;
    message << "task '" << name << "': " << names.size() << " joint names but "
            << positions.size() << " positions and " << velocities.size() << " velocities";
    throw std::invalid_argument(message.str());
  }
  if (!readsOnlyJoints()) {
    throw std::invalid_argument("task '" + name +
                                "' observes base or contact quantities, which joint states lack");
  }
  const JointBinding binding = bind(names);
  out->resize(observationSize());
  observe(binding, positions, velocities, *out);
}

bool Task::unhealthy(const JointBinding& binding, const TaskInputs& inputs) const {
  for (std::size_t i = 0; i < healthy.size(); ++i) {
    const HealthyBound& bound = healthy[i];
    const double value = valueOf(bound.quantity, binding.healthy[i], inputs);
    // Written so that NaN counts as unhealthy.
    if (!(value > bound.low && value < bound.high)) return true;
  }
  return false;
}

void Task::controlFromAction(const Eigen::Ref<const Eigen::VectorXd>& action,
                             Eigen::Ref<Eigen::VectorXd> control) const {
  if (action.size() != actionSize()) {
    std::ostringstream message;
    message << "task '" << name << "': action has " << action.size() << " entries, expected "
            << actionSize();
    throw std::invalid_argument(message.str());
  }
  if (!action.allFinite()) {
    throw std::invalid_argument("task '" + name + "': action has a non-finite entry");
  }
  if (!isDiscrete()) {
    control = action;
    return;
  }
  const double index = action[0];
  if (index != std::floor(index) || index < 0 || index >= numActions()) {
    std::ostringstream message;
    message << "task '" << name << "': discrete action " << index
            << " is not an integer in [0, " << numActions() << ")";
    throw std::invalid_argument(message.str());
  }
  control = discrete_controls[static_cast<std::size_t>(index)];
}

double Task::reward(const double* term_values, bool ended) const {
  double r = 0.0;
  for (std::size_t i = 0; i < reward_terms.size(); ++i) {
    const RewardTerm& term = reward_terms[i];
    switch (term.kind) {
      case RewardKind::kForwardVelocity:
        r += term.weight * term_values[i];
        break;
      case RewardKind::kAliveBonus:
        if (!(term.nonterminal && ended)) r += term.weight;
        break;
      case RewardKind::kControlCost:
      case RewardKind::kContactCost:
      case RewardKind::kFootImpact:
        r -= term.weight * term_values[i];
        break;
    }
  }
  return r;
}

}  // namespace trpo_ros
