#include "trpo_ros/sim/policy_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/task_file.h"

namespace trpo_ros {

PolicyController::PolicyController(const PolicyFileContents& contents,
                                   const PolicyControllerSettings& settings)
    : contents_(contents), ignore_extra_joints_(settings.ignore_extra_joints) {
  // A version-2 policy file, or a /policy message, carries its task definition and control
  // period: no task file or MuJoCo model is needed (a robot's computer). Else the task
  // resolves by name or file.
  const DeploymentRecipe& recipe = contents.recipe;
  const bool self_contained = settings.task_file.empty() && !recipe.task_definition.empty();
  // Named <task>.yaml so that a definition without `name:` still names the policy's task.
  task_ = self_contained ? parseTaskFile(recipe.task_definition,
                                         "(policy file)/" + contents.task + ".yaml",
                                         /*require_model=*/false)
                         : resolveTask(contents.task, settings.task_file, settings.task_directory);
  const Task& task = task_;
  if (task.name != contents.task) {
    throw std::invalid_argument("policy is for task '" + contents.task + "', ~task_file '" +
                                settings.task_file + "' defines task '" + task.name + "'");
  }
  // Which base-state messages the observation reads (none for a fixed-base task);
  // contact forces are refused here.
  base_needs_ = baseStateNeeds(task, settings.base_orientation_source);
  const PolicyArchitecture& a = contents.architecture;
  const int actions = task.isDiscrete() ? task.numActions() : task.controlSize();
  const std::string expected_distribution = task.isDiscrete() ? "categorical" : "gaussian";
  if (a.distribution != expected_distribution || a.observation_size != task.observationSize() ||
      a.action_size != actions) {
    std::ostringstream message;
    message << "policy (" << a.distribution << ", " << a.observation_size << " observations, "
            << a.action_size << " actions) does not fit task '" << task.name << "' ("
            << expected_distribution << ", " << task.observationSize() << " observations, "
            << actions << " actions)";
    throw std::invalid_argument(message.str());
  }
  for (const std::string& joint : task.observationJoints()) {
    if (std::find(contents.joint_names.begin(), contents.joint_names.end(), joint) ==
        contents.joint_names.end()) {
      throw std::invalid_argument("policy joint_names (" + joinNames(contents.joint_names) +
                                  ") lack joint '" + joint + "' that task '" + task.name +
                                  "' observes");
    }
  }
  if (contents.action_low.size() != 0 && contents.action_low.size() != task.controlSize()) {
    throw std::invalid_argument("policy has " + std::to_string(contents.action_low.size()) +
                                " action bounds, task '" + task.name + "' has " +
                                std::to_string(task.controlSize()) + " actuators");
  }
  policy_ = std::make_unique<StochasticPolicy>(makePolicy(contents));

  // The control period (unless control_rate is set) and, in physical units, the gears
  // (efforts) or the actuators' joints (position targets): from a policy file's recipe or
  // the task file, else from the task's model.
  const bool position = task.action_mode == ActionMode::kPosition;
  const bool physical = settings.command_units == CommandUnits::kEffort;
  Eigen::VectorXd gear = Eigen::VectorXd::Ones(task.controlSize());
  std::vector<std::string> joints;
  if (self_contained && recipe.actuator_joints.size() == task.actuators.size()) {
    joints = recipe.actuator_joints;
  } else if (task.declared_actuators.size() == task.actuators.size()) {
    for (const ActuatorDeclaration& declared : task.declared_actuators) joints.push_back(declared.joint);
  }
  const bool have_period =
      settings.control_rate > 0.0 || (self_contained && recipe.control_period > 0.0);
  const bool have_gear = self_contained && recipe.actuator_gear.size() == task.controlSize();
  if (!have_period || (physical && !position && !have_gear) ||
      (physical && position && joints.empty())) {
    EnvironmentSettings environment;
    environment.task = task.name;
    environment.task_file = settings.task_file;
    environment.task_directory = settings.task_directory;
    try {
      const Environment model(environment);
      period_ = model.dt();
      if (physical && !position) gear = commandScale(model.model(), settings.command_units);
      joints = model.actuatorJoints();
    } catch (const ModelError& error) {
      throw std::invalid_argument(error.what());
    }
  } else {
    if (self_contained && recipe.control_period > 0.0) period_ = recipe.control_period;
    if (physical && !position) {
      for (Eigen::Index i = 0; i < recipe.actuator_gear.size(); ++i) {
        if (!std::isfinite(recipe.actuator_gear[i]) || recipe.actuator_gear[i] == 0.0) {
          throw std::invalid_argument("policy file: actuator '" + task.actuators[i] +
                                      "' has gear " + std::to_string(recipe.actuator_gear[i]) +
                                      ": efforts cannot be computed; use ~command_units normalized");
        }
      }
      gear = recipe.actuator_gear;
    }
  }
  // JointGroupPositionController: target q* = default + scale x action (m or rad); else
  // efforts (gear x control) or the control, within the policy's action bounds.
  const Eigen::Index n = task.controlSize();
  const bool bounded = contents.action_low.size() == n;
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::VectorXd low = bounded ? contents.action_low : Eigen::VectorXd::Constant(n, -inf);
  const Eigen::VectorXd high = bounded ? contents.action_high : Eigen::VectorXd::Constant(n, inf);
  if (physical && position) {
    mapping_ = positionMapping(task.pd);
  } else {
    mapping_ = CommandMapping{Eigen::VectorXd::Zero(n), gear, low, high};
  }
  if (settings.control_rate > 0.0) period_ = 1.0 / settings.control_rate;
  if (!(period_ > 0.0) || !std::isfinite(period_)) {
    throw std::invalid_argument("policy for task '" + task.name + "': control period " +
                                std::to_string(period_) + " s is not a positive time; set ~control_rate");
  }
  observation_.resize(task.observationSize());
  history_ = ObservationHistory(task);
  action_.resize(policy_->actionSize());
  control_.resize(task.controlSize());
  command_ = Eigen::VectorXd::Zero(task.controlSize());
  command_names_ = physical && position ? joints : task.actuators;
}

PolicyController::Answer PolicyController::answer(const std::vector<std::string>& names,
                                                  const std::vector<double>& positions,
                                                  const std::vector<double>& velocities,
                                                  double stamp, const TaskInputs& base) {
  observeJointState(names, positions, velocities, task_, contents_.joint_names,
                        ignore_extra_joints_, base, &binding_, &observation_);
  // Seconds until the next control instant: more than half a period early means this
  // state falls between two instants (decimated); more than two periods early means the
  // clock jumped back, and a state more than a period late restarts the schedule.
  const bool again = stamp == last_command_stamp_;
  if (!again) {  // else the same state again: answer it again
    const double early = next_command_ - stamp;
    const bool scheduled = next_command_ != 0.0 && early <= 2.0 * period_;
    if (scheduled && early > 0.5 * period_) return Answer::kDecimated;
    next_command_ = (scheduled && early > -period_ ? next_command_ : stamp) + period_;
  }
  last_command_stamp_ = stamp;
  if (history_.active()) {
    // The state answered again is completed as the first time: its memory is not advanced.
    if (again) {
      history_.repeat(observation_);
    } else {
      history_.complete(observation_);
    }
  }
  if (!computeControl()) return Answer::kNonFinite;
  if (history_.active()) history_.setLastCommand(control_);
  computeCommand();
  return Answer::kCommand;
}

void PolicyController::commandZero() {
  next_command_ = 0.0;
  control_.setZero();
  // The last action the robot got: zero (position mode: action 0, the default pose).
  if (history_.active()) history_.setLastCommand(control_);
  computeCommand();
}

bool PolicyController::computeControl() {
  policy_->meanAction(observation_, action_);
  if (task_.isDiscrete()) {
    task_.controlFromAction(action_, control_);
  } else {
    control_ = action_;
  }
  if (contents_.action_low.size() == control_.size()) {
    control_ = control_.cwiseMax(contents_.action_low).cwiseMin(contents_.action_high);
  }
  // Position mode: the Environment clamps the action to [-1, 1] before q* = q0 + s a.
  if (task_.action_mode == ActionMode::kPosition) control_ = control_.cwiseMax(-1.0).cwiseMin(1.0);
  return control_.allFinite();
}

void PolicyController::computeCommand() {
  for (Eigen::Index a = 0; a < control_.size(); ++a) command_[a] = mapping_.command(a, control_[a]);
}

}  // namespace trpo_ros
