#include "trpo_ros/sim/task.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace trpo_ros {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

void addUnique(const std::string& name, std::vector<std::string>* names) {
  if (!name.empty() && std::find(names->begin(), names->end(), name) == names->end()) {
    names->push_back(name);
  }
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

double jointValue(JointQuantity quantity, int index, const Eigen::Ref<const Eigen::VectorXd>& pos,
                  const Eigen::Ref<const Eigen::VectorXd>& vel) {
  return quantity == JointQuantity::kPosition ? pos[index] : vel[index];
}

std::vector<ObservationEntry> entries(const std::vector<std::string>& joints,
                                      JointQuantity quantity, double clip = kInf) {
  std::vector<ObservationEntry> result;
  for (const std::string& joint : joints) result.push_back({joint, quantity, clip});
  return result;
}

std::vector<ObservationEntry> concat(std::vector<ObservationEntry> a,
                                     const std::vector<ObservationEntry>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

Eigen::VectorXd scalar(double value) { return Eigen::VectorXd::Constant(1, value); }

// Barto, Sutton and Anderson (1983): fail when |x| > 2.4 m or |theta| > 12 degrees;
// +1 per step; 0.02 s steps (Euler at 0.01 s, frame skip 2). Reset: all four state
// variables U(-0.05, 0.05), as common implementations do. Episode limit 500 steps (10 s).
Task cartpole(bool discrete) {
  Task task;
  task.name = discrete ? "cartpole_discrete" : "cartpole";
  task.robot = "cartpole";
  task.actuators = {"cart_force"};
  task.observation = {{"cart_joint", JointQuantity::kPosition},
                      {"pole_joint", JointQuantity::kPosition},
                      {"cart_joint", JointQuantity::kVelocity},
                      {"pole_joint", JointQuantity::kVelocity}};
  task.healthy = {{"cart_joint", JointQuantity::kPosition, -2.4, 2.4},
                  {"pole_joint", JointQuantity::kPosition, -12.0 * kPi / 180.0, 12.0 * kPi / 180.0}};
  task.alive_bonus = 1.0;
  task.reset_noise = 0.05;
  task.frame_skip = 2;
  task.episode_limit = 500;
  // Push left / push right with the full 10 N, Barto's bang-bang action.
  if (discrete) task.discrete_controls = {scalar(-1.0), scalar(1.0)};
  return task;
}

const std::vector<std::string> kSwimmerJoints = {"slider1", "slider2", "free_body_rot",
                                                 "motor1_rot", "motor2_rot"};
const std::vector<std::string> kHopperJoints = {"rootx", "rootz", "rooty", "thigh_joint",
                                                "leg_joint", "foot_joint"};
const std::vector<std::string> kWalkerJoints = {
    "rootx", "rootz", "rooty", "thigh_joint", "leg_joint", "foot_joint",
    "thigh_left_joint", "leg_left_joint", "foot_left_joint"};

std::vector<std::string> drop(const std::vector<std::string>& joints, std::size_t count) {
  return {joints.begin() + static_cast<std::ptrdiff_t>(count), joints.end()};
}

// Gymnasium Swimmer-v4: obs qpos[2:], qvel; r = v_x - 1e-4 |a|^2; never terminates.
// Paper (8.1): 10-D state (all qpos and qvel), r = v_x - 1e-5 |u|^2.
Task swimmer(bool paper) {
  Task task;
  task.name = paper ? "swimmer_paper" : "swimmer";
  task.robot = "swimmer";
  task.actuators = {"motor1", "motor2"};
  task.observation = concat(entries(paper ? kSwimmerJoints : drop(kSwimmerJoints, 2),
                                    JointQuantity::kPosition),
                            entries(kSwimmerJoints, JointQuantity::kVelocity));
  task.forward_joint = "slider1";
  task.forward_weight = 1.0;
  task.control_cost_weight = paper ? 1e-5 : 1e-4;
  task.reset_noise = 0.1;
  task.frame_skip = 4;
  task.episode_limit = 1000;
  return task;
}

// Gymnasium Hopper-v4: obs qpos[1:], clip(qvel, -10, 10); r = v_x + 1 - 1e-3 |a|^2 (the
// +1 also on the terminating step); healthy while z > 0.7, |pitch| < 0.2 and every entry
// of concat(qpos, qvel)[2:] lies in (-100, 100).
// Paper (8.1): 12-D state (all qpos and qvel), r = v_x - 1e-5 |u|^2 + 1 per non-terminal
// step, ended on torso height and angle (the thresholds above; the paper gives none).
Task hopper(bool paper) {
  Task task;
  task.name = paper ? "hopper_paper" : "hopper";
  task.robot = "hopper";
  task.actuators = {"thigh_motor", "leg_motor", "foot_motor"};
  task.forward_joint = "rootx";
  task.forward_weight = 1.0;
  task.alive_bonus = 1.0;
  task.healthy = {{"rootz", JointQuantity::kPosition, 0.7, kInf},
                  {"rooty", JointQuantity::kPosition, -0.2, 0.2}};
  if (paper) {
    task.observation = concat(entries(kHopperJoints, JointQuantity::kPosition),
                              entries(kHopperJoints, JointQuantity::kVelocity));
    task.control_cost_weight = 1e-5;
    task.alive_bonus_nonterminal = true;
  } else {
    task.observation = concat(entries(drop(kHopperJoints, 1), JointQuantity::kPosition),
                              entries(kHopperJoints, JointQuantity::kVelocity, 10.0));
    task.control_cost_weight = 1e-3;
    for (const std::string& joint : drop(kHopperJoints, 2)) {
      task.healthy.push_back({joint, JointQuantity::kPosition, -100.0, 100.0});
    }
    for (const std::string& joint : kHopperJoints) {
      task.healthy.push_back({joint, JointQuantity::kVelocity, -100.0, 100.0});
    }
  }
  task.reset_noise = 5e-3;
  task.frame_skip = 4;
  task.episode_limit = 1000;
  return task;
}

// Gymnasium Walker2d-v4: obs qpos[1:], clip(qvel, -10, 10); r = v_x + 1 - 1e-3 |a|^2;
// healthy while 0.8 < z < 2 and -1 < pitch < 1.
// Paper (8.1): 18-D state (all qpos and qvel), the hopper's reward, plus a penalty on
// strong foot impacts (its form is not given; ours: 0.05 sum_feet max(0, F/(M g) - 1)^2,
// so standing or walking on one foot, F ~ M g, costs nothing while landing from a hop at
// several body weights does).
Task walker(bool paper) {
  Task task;
  task.name = paper ? "walker2d_paper" : "walker2d";
  task.robot = "walker2d";
  task.actuators = {"thigh_motor", "leg_motor", "foot_motor",
                    "thigh_left_motor", "leg_left_motor", "foot_left_motor"};
  task.forward_joint = "rootx";
  task.forward_weight = 1.0;
  task.alive_bonus = 1.0;
  task.healthy = {{"rootz", JointQuantity::kPosition, 0.8, 2.0},
                  {"rooty", JointQuantity::kPosition, -1.0, 1.0}};
  if (paper) {
    task.observation = concat(entries(kWalkerJoints, JointQuantity::kPosition),
                              entries(kWalkerJoints, JointQuantity::kVelocity));
    task.control_cost_weight = 1e-5;
    task.alive_bonus_nonterminal = true;
    task.impact_weight = 0.05;
    task.impact_geoms = {"foot_geom", "foot_left_geom"};
  } else {
    task.observation = concat(entries(drop(kWalkerJoints, 1), JointQuantity::kPosition),
                              entries(kWalkerJoints, JointQuantity::kVelocity, 10.0));
    task.control_cost_weight = 1e-3;
  }
  task.reset_noise = 5e-3;
  task.frame_skip = 4;
  task.episode_limit = 1000;
  return task;
}

}  // namespace

std::vector<std::string> taskNames() {
  return {"cartpole", "cartpole_discrete", "swimmer", "hopper", "walker2d",
          "swimmer_paper", "hopper_paper", "walker2d_paper"};
}

Task makeTask(const std::string& name) {
  if (name == "cartpole") return cartpole(false);
  if (name == "cartpole_discrete") return cartpole(true);
  if (name == "swimmer") return swimmer(false);
  if (name == "swimmer_paper") return swimmer(true);
  if (name == "hopper") return hopper(false);
  if (name == "hopper_paper") return hopper(true);
  if (name == "walker2d") return walker(false);
  if (name == "walker2d_paper") return walker(true);
  std::ostringstream message;
  message << "unknown task '" << name << "'; known tasks:";
  for (const std::string& known : taskNames()) message << " " << known;
  throw std::invalid_argument(message.str());
}

std::vector<std::string> Task::observationJoints() const {
  std::vector<std::string> joints;
  for (const ObservationEntry& entry : observation) addUnique(entry.joint, &joints);
  return joints;
}

std::vector<std::string> Task::requiredJoints() const {
  std::vector<std::string> joints = observationJoints();
  for (const HealthyBound& bound : healthy) addUnique(bound.joint, &joints);
  addUnique(forward_joint, &joints);
  return joints;
}

JointBinding Task::bind(const std::vector<std::string>& joint_names) const {
  JointBinding binding;
  for (const ObservationEntry& entry : observation) {
    binding.observation.push_back(findJoint(joint_names, entry.joint, name));
  }
  for (const HealthyBound& bound : healthy) {
    binding.healthy.push_back(findJoint(joint_names, bound.joint, name));
  }
  if (!forward_joint.empty()) binding.forward = findJoint(joint_names, forward_joint, name);
  return binding;
}

void Task::observe(const JointBinding& binding, const Eigen::Ref<const Eigen::VectorXd>& positions,
                   const Eigen::Ref<const Eigen::VectorXd>& velocities,
                   Eigen::Ref<Eigen::VectorXd> out) const {
  for (std::size_t i = 0; i < observation.size(); ++i) {
    const ObservationEntry& entry = observation[i];
    const double value = jointValue(entry.quantity, binding.observation[i], positions, velocities);
    out[static_cast<Eigen::Index>(i)] = std::clamp(value, -entry.clip, entry.clip);
  }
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
  const JointBinding binding = bind(names);
  out->resize(observationSize());
  observe(binding, positions, velocities, *out);
}

bool Task::terminated(const JointBinding& binding, const Eigen::Ref<const Eigen::VectorXd>& positions,
                      const Eigen::Ref<const Eigen::VectorXd>& velocities) const {
  for (std::size_t i = 0; i < healthy.size(); ++i) {
    const HealthyBound& bound = healthy[i];
    const double value = jointValue(bound.quantity, binding.healthy[i], positions, velocities);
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

double Task::reward(double forward_velocity, const Eigen::Ref<const Eigen::VectorXd>& control,
                    bool terminal, double impact) const {
  double r = forward_weight * forward_velocity - control_cost_weight * control.squaredNorm() -
             impact_weight * impact;
  if (!(alive_bonus_nonterminal && terminal)) r += alive_bonus;
  return r;
}

}  // namespace trpo_ros
