#include "trpo_ros/sim/task_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "task_file_reader.h"

namespace trpo_ros {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();


std::string folderOf(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

std::string stemOf(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  std::string file = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::size_t dot = file.rfind('.');
  return dot == std::string::npos ? file : file.substr(0, dot);
}

using task_file::Reader;

const std::vector<std::string> kObservationTypes = {
    "joint_position",       "joint_velocity", "base_height", "base_orientation",
    "base_linear_velocity", "base_angular_velocity", "base_tilt", "contact_force", "last_action"};
const std::vector<std::string> kHealthyTypes = {
    "joint_position",        "joint_velocity", "base_height", "base_tilt",
    "base_linear_velocity",  "base_angular_velocity", "observation"};
const std::vector<std::string> kRewardTypes = {"forward_velocity", "control_cost", "alive_bonus",
                                               "contact_cost", "foot_impact"};
const std::vector<std::string> kAxes = {"x", "y", "z"};

int axisIndex(const std::string& axis) {
  return static_cast<int>(std::find(kAxes.begin(), kAxes.end(), axis) - kAxes.begin());
}

// The axes of a vector entry: all three unless `axes` lists some.
std::vector<int> axesOf(const Reader& r, const YAML::Node& item, const std::string& key) {
  if (!item["axes"]) return {0, 1, 2};
  std::vector<int> axes;
  const std::vector<std::string> names = r.strings(item["axes"], key + ".axes");
  for (std::size_t i = 0; i < names.size(); ++i) {
    r.choice(item["axes"][i], Reader::index(key + ".axes", i), kAxes);
    axes.push_back(axisIndex(names[i]));
  }
  return axes;
}

void readObservation(const Reader& r, const YAML::Node& list, Task* task) {
  const std::string key = "observation";
  r.requireSequence(list, key);
  if (list.size() == 0) r.fail(key, "empty list: a policy needs at least one observation entry");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string k = Reader::index(key, i);
    const YAML::Node item = list[i];
    r.requireMap(item, k);
    const std::string type = r.choice(r.required(item, k, "type"), k + ".type", kObservationTypes);
    const double clip = item["clip"] ? r.positive(item["clip"], k + ".clip", true) : kInf;
    // history: N = this entry's values now and at the N - 1 previous steps, newest first.
    const int history = item["history"] ? r.integer(item["history"], k + ".history", 1) : 1;
    const std::size_t first = task->observation.size();
    ObservationEntry entry;
    entry.clip = clip;
    if (type == "joint_position" || type == "joint_velocity") {
      r.checkKeys(item, k, {"type", "joints", "clip", "history"});
      entry.quantity = type == "joint_position" ? Quantity::kJointPosition : Quantity::kJointVelocity;
      const std::vector<std::string> joints = r.strings(r.required(item, k, "joints"), k + ".joints");
      for (std::size_t j = 0; j < joints.size(); ++j) {
        entry.name = joints[j];
        entry.key = Reader::index(k + ".joints", j);
        task->observation.push_back(entry);
      }
    } else if (type == "base_height" || type == "base_tilt") {
      r.checkKeys(item, k, {"type", "clip", "history"});
      entry.quantity = type == "base_height" ? Quantity::kBaseHeight : Quantity::kBaseTilt;
      entry.key = k;
      task->observation.push_back(entry);
    } else if (type == "base_orientation") {
      r.checkKeys(item, k, {"type", "form", "clip", "history"});
      // quaternion: canonical sign (deployable); qpos: as MuJoCo integrates it (Gymnasium's).
      const std::string form =
          r.choice(r.required(item, k, "form"), k + ".form", {"gravity", "quaternion", "qpos"});
      entry.quantity = form == "gravity"      ? Quantity::kBaseGravity
                       : form == "quaternion" ? Quantity::kBaseQuaternion
                                              : Quantity::kBaseQposQuaternion;
      entry.key = k;
      for (int c = 0; c < (form == "gravity" ? 3 : 4); ++c) {
        entry.component = c;
        task->observation.push_back(entry);
      }
    } else if (type == "base_linear_velocity") {
      // frame: base (default, what a robot's odometry twist gives) or world (MuJoCo's
      // free-joint qvel, Gymnasium's Ant-v4).
      r.checkKeys(item, k, {"type", "axes", "frame", "clip", "history"});
      const std::string frame =
          item["frame"] ? r.choice(item["frame"], k + ".frame", {"base", "world"}) : "base";
      entry.quantity = frame == "base" ? Quantity::kBaseLinearVelocity : Quantity::kBaseWorldLinearVelocity;
      entry.key = k;
      for (const int axis : axesOf(r, item, k)) {
        entry.component = axis;
        task->observation.push_back(entry);
      }
    } else if (type == "base_angular_velocity") {
      r.checkKeys(item, k, {"type", "axes", "clip", "history"});
      entry.quantity = Quantity::kBaseAngularVelocity;
      entry.key = k;
      for (const int axis : axesOf(r, item, k)) {
        entry.component = axis;
        task->observation.push_back(entry);
      }
    } else if (type == "last_action") {
      r.checkKeys(item, k, {"type", "clip", "history"});
      entry.quantity = Quantity::kLastAction;
      entry.key = k;
      for (int a = 0; a < task->controlSize(); ++a) {
        entry.component = a;
        task->observation.push_back(entry);
      }
    } else {  // contact_force
      r.checkKeys(item, k, {"type", "bodies", "axes", "clip", "history"});
      entry.quantity = Quantity::kContactForce;
      const std::vector<std::string> bodies = r.strings(r.required(item, k, "bodies"), k + ".bodies");
      const std::vector<int> axes = axesOf(r, item, k);
      for (std::size_t b = 0; b < bodies.size(); ++b) {
        if (std::find(task->contact_bodies.begin(), task->contact_bodies.end(), bodies[b]) ==
            task->contact_bodies.end()) {
          task->contact_bodies.push_back(bodies[b]);
        }
        entry.name = bodies[b];
        entry.key = Reader::index(k + ".bodies", b);
        for (const int axis : axes) {
          entry.component = axis;
          task->observation.push_back(entry);
        }
      }
    }
    const std::size_t last = task->observation.size();
    for (int lag = 1; lag < history; ++lag) {
      for (std::size_t e = first; e < last; ++e) {
        ObservationEntry lagged = task->observation[e];
        lagged.lag = lag;
        task->observation.push_back(lagged);
      }
    }
  }
}

// Units of a range: angles may be given in degrees (converted here; a slide joint or a
// length with unit deg is refused when the model is bound).
std::pair<double, double> rangeInUnit(const Reader& r, const YAML::Node& item, const std::string& k,
                                      const std::vector<std::string>& units, std::string* unit) {
  std::pair<double, double> range = r.range(r.required(item, k, "range"), k + ".range");
  *unit = item["unit"] ? r.choice(item["unit"], k + ".unit", units) : units.front();
  if (*unit == "deg" || *unit == "deg/s") {
    range.first = range.first * kPi / 180.0;
    range.second = range.second * kPi / 180.0;
  }
  return range;
}

void readTermination(const Reader& r, const YAML::Node& node, Task* task) {
  const std::string key = "termination";
  r.requireMap(node, key);
  r.checkKeys(node, key, {"terminate_when_unhealthy", "healthy"});
  if (node["terminate_when_unhealthy"]) {
    task->terminate_when_unhealthy =
        r.boolean(node["terminate_when_unhealthy"], key + ".terminate_when_unhealthy");
  }
  const std::string hk = key + ".healthy";
  const YAML::Node list = r.required(node, key, "healthy");
  r.requireSequence(list, hk);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string k = Reader::index(hk, i);
    const YAML::Node item = list[i];
    r.requireMap(item, k);
    const std::string type = r.choice(r.required(item, k, "type"), k + ".type", kHealthyTypes);
    HealthyBound bound;
    std::string unit;
    if (type == "joint_position" || type == "joint_velocity") {
      r.checkKeys(item, k, {"type", "joints", "range", "unit"});
      const bool position = type == "joint_position";
      bound.quantity = position ? Quantity::kJointPosition : Quantity::kJointVelocity;
      const auto range = rangeInUnit(r, item, k,
                                     position ? std::vector<std::string>{"native", "rad", "deg", "m"}
                                              : std::vector<std::string>{"native", "rad/s", "deg/s", "m/s"},
                                     &unit);
      bound.low = range.first;
      bound.high = range.second;
      const std::vector<std::string> joints = r.strings(r.required(item, k, "joints"), k + ".joints");
      for (std::size_t j = 0; j < joints.size(); ++j) {
        bound.name = joints[j];
        bound.key = Reader::index(k + ".joints", j);
        bound.unit = unit == "native" ? "" : unit;
        task->healthy.push_back(bound);
      }
      continue;
    }
    if (type == "base_height") {
      r.checkKeys(item, k, {"type", "range", "unit"});
      bound.quantity = Quantity::kBaseHeight;
      std::tie(bound.low, bound.high) = rangeInUnit(r, item, k, {"m"}, &unit);
    } else if (type == "base_tilt") {
      r.checkKeys(item, k, {"type", "range", "unit"});
      bound.quantity = Quantity::kBaseTilt;
      std::tie(bound.low, bound.high) = rangeInUnit(r, item, k, {"rad", "deg"}, &unit);
    } else if (type == "base_linear_velocity" || type == "base_angular_velocity") {
      r.checkKeys(item, k, {"type", "axis", "range", "unit"});
      const bool linear = type == "base_linear_velocity";
      bound.quantity = linear ? Quantity::kBaseLinearVelocity : Quantity::kBaseAngularVelocity;
      bound.component = axisIndex(r.choice(r.required(item, k, "axis"), k + ".axis", kAxes));
      std::tie(bound.low, bound.high) = rangeInUnit(
          r, item, k, linear ? std::vector<std::string>{"m/s"} : std::vector<std::string>{"rad/s", "deg/s"},
          &unit);
    } else {  // observation
      r.checkKeys(item, k, {"type", "index", "range"});
      bound.quantity = Quantity::kObservation;
      bound.component = r.integer(r.required(item, k, "index"), k + ".index", 0);
      if (bound.component >= task->observationSize()) {
        r.fail(k + ".index", std::to_string(bound.component) + " is past the observation's " +
                                 std::to_string(task->observationSize()) + " entries");
      }
      const ObservationEntry& observed = task->observation[static_cast<std::size_t>(bound.component)];
      if (observed.lag > 0 || observed.quantity == Quantity::kLastAction) {
        r.fail(k + ".index", "entry " + std::to_string(bound.component) + " (" + observed.key +
                                 ") is a past value or the last action; a bound reads a current state");
      }
      std::tie(bound.low, bound.high) = r.range(r.required(item, k, "range"), k + ".range");
    }
    bound.key = k;
    task->healthy.push_back(bound);
  }
}

void readReward(const Reader& r, const YAML::Node& list, Task* task) {
  const std::string key = "reward";
  r.requireSequence(list, key);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string k = Reader::index(key, i);
    const YAML::Node item = list[i];
    r.requireMap(item, k);
    const std::string type = r.choice(r.required(item, k, "type"), k + ".type", kRewardTypes);
    RewardTerm term;
    term.key = k;
    term.weight = r.number(r.required(item, k, "weight"), k + ".weight");
    if (type == "forward_velocity") {
      r.checkKeys(item, k, {"type", "weight", "joint", "body", "axis"});
      term.kind = RewardKind::kForwardVelocity;
      if (item["joint"] && item["body"]) r.fail(k, "give joint or body, not both");
      if (item["joint"]) {
        if (item["axis"]) r.fail(k + ".axis", "only with body (a joint has one coordinate)");
        term.joint = r.string(item["joint"], k + ".joint");
      } else if (item["body"]) {
        term.body = r.string(item["body"], k + ".body");
        term.axis = axisIndex(r.choice(r.required(item, k, "axis"), k + ".axis", kAxes));
      } else {
        r.fail(k, "forward_velocity needs a joint (its position's rate) or a body and an axis");
      }
    } else if (type == "control_cost") {
      r.checkKeys(item, k, {"type", "weight"});
      term.kind = RewardKind::kControlCost;
    } else if (type == "alive_bonus") {
      r.checkKeys(item, k, {"type", "weight", "nonterminal"});
      term.kind = RewardKind::kAliveBonus;
      if (item["nonterminal"]) term.nonterminal = r.boolean(item["nonterminal"], k + ".nonterminal");
    } else if (type == "contact_cost") {
      r.checkKeys(item, k, {"type", "weight", "bodies", "clip"});
      term.kind = RewardKind::kContactCost;
      term.names = r.strings(r.required(item, k, "bodies"), k + ".bodies");
      if (item["clip"]) term.clip = r.positive(item["clip"], k + ".clip", true);
    } else {  // foot_impact
      r.checkKeys(item, k, {"type", "weight", "geoms"});
      term.kind = RewardKind::kFootImpact;
      term.names = r.strings(r.required(item, k, "geoms"), k + ".geoms");
    }
    task->reward_terms.push_back(term);
  }
}

ResetNoise readNoise(const Reader& r, const YAML::Node& node, const std::string& key) {
  r.requireMap(node, key);
  r.checkKeys(node, key, {"distribution", "scale"});
  ResetNoise noise;
  const std::string distribution =
      r.choice(r.required(node, key, "distribution"), key + ".distribution", {"uniform", "normal"});
  noise.distribution = distribution == "uniform" ? NoiseDistribution::kUniform : NoiseDistribution::kNormal;
  noise.scale = r.nonNegative(r.required(node, key, "scale"), key + ".scale");
  return noise;
}

void readAction(const Reader& r, const YAML::Node& node, Task* task) {
  const std::string key = "action";
  r.requireMap(node, key);
  r.checkKeys(node, key, {"mode", "actuators", "discrete"});
  if (node["mode"]) {
    const std::string mode = r.choice(node["mode"], key + ".mode", {"effort", "position"});
    task->action_mode = mode == "effort" ? ActionMode::kEffort : ActionMode::kPosition;
  }
  const bool position = task->action_mode == ActionMode::kPosition;
  const std::string ak = key + ".actuators";
  const YAML::Node list = r.required(node, key, "actuators");
  r.requireSequence(list, ak);
  if (list.size() == 0) r.fail(ak, "empty list: a task needs at least one actuator");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string k = Reader::index(ak, i);
    const YAML::Node item = list[i];
    std::string name;
    if (item.IsScalar()) {
      if (position) r.fail(k, "position mode needs a map with stiffness, damping (and default, scale)");
      name = r.string(item, k);
    } else {
      r.requireMap(item, k);
      std::vector<std::string> allowed = {"name", "joint", "gear", "control_range"};
      if (position) allowed.insert(allowed.end(), {"stiffness", "damping", "default", "scale"});
      r.checkKeys(item, k, allowed);
      name = r.string(r.required(item, k, "name"), k + ".name");
      if (item["joint"]) {
        ActuatorDeclaration declared;
        declared.name = name;
        declared.key = k;
        declared.joint = r.string(item["joint"], k + ".joint");
        declared.gear = r.positive(r.required(item, k, "gear"), k + ".gear");
        std::tie(declared.control_low, declared.control_high) =
            r.range(r.required(item, k, "control_range"), k + ".control_range");
        if (!std::isfinite(declared.control_low) || !std::isfinite(declared.control_high)) {
          r.fail(k + ".control_range", "must be finite (the policy's actions are bounded by it)");
        }
        task->declared_actuators.push_back(declared);
      } else if (item["gear"] || item["control_range"]) {
        r.fail(k, "gear and control_range declare a new actuator and need its joint; the model's "
                  "own actuators keep their gear and range");
      }
      if (position) {
        PdGains gains;
        gains.stiffness = r.nonNegative(r.required(item, k, "stiffness"), k + ".stiffness");
        gains.damping = r.nonNegative(r.required(item, k, "damping"), k + ".damping");
        if (item["default"]) gains.default_position = r.number(item["default"], k + ".default");
        if (item["scale"]) gains.scale = r.positive(item["scale"], k + ".scale");
        task->pd.push_back(gains);
      }
    }
    if (std::find(task->actuators.begin(), task->actuators.end(), name) != task->actuators.end()) {
      r.fail(k, "actuator '" + name + "' is listed twice");
    }
    task->actuators.push_back(name);
  }
  if (!task->declared_actuators.empty() && task->declared_actuators.size() != task->actuators.size()) {
    r.fail(ak, "either every actuator declares its joint (added to the model) or none does (the "
               "model's own actuators)");
  }
  if (node["discrete"]) {
    const std::string dk = key + ".discrete";
    const YAML::Node table = node["discrete"];
    r.requireSequence(table, dk);
    if (table.size() < 2) r.fail(dk, "a discrete action table needs at least 2 rows");
    for (std::size_t i = 0; i < table.size(); ++i) {
      const std::string k = Reader::index(dk, i);
      r.requireSequence(table[i], k);
      if (table[i].size() != task->actuators.size()) {
        r.fail(k, std::to_string(table[i].size()) + " entries, one per actuator expected (" +
                      std::to_string(task->actuators.size()) + ")");
      }
      Eigen::VectorXd row(static_cast<Eigen::Index>(table[i].size()));
      for (std::size_t j = 0; j < table[i].size(); ++j) {
        row[static_cast<Eigen::Index>(j)] = r.number(table[i][j], Reader::index(k, j));
      }
      task->discrete_controls.push_back(row);
    }
  }
}

}  // namespace

Task parseTaskFile(const std::string& text, const std::string& path, bool require_model) {
  const Reader r(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    r.fail("", std::string("not valid YAML: ") + e.what());
  }
  r.requireMap(root, "");
  r.checkKeys(root, "", {"name", "description", "model", "base_joint", "frame_skip", "episode_limit",
                         "action", "observation", "reward", "termination", "reset",
                         "randomization", "observation_noise", "action_delay", "observation_delay",
                         "perturbation"});
  Task task;
  task.source_file = path;
  task.source_text = text;
  task.name = root["name"] ? r.string(root["name"], "name") : stemOf(path);
  if (root["description"]) r.string(root["description"], "description");

  const std::string model = r.string(r.required(root, "", "model"), "model");
  task.model_file = model[0] == '/' ? model : folderOf(path) + "/" + model;
  if (require_model && !std::ifstream(task.model_file)) {
    r.fail("model", "model file '" + task.model_file + "' cannot be read (paths are relative to "
                    "the task file's folder)");
  }
  const std::string extension = task.model_file.substr(std::min(task.model_file.size(), task.model_file.rfind('.') + 1));
  if (extension != "xml" && extension != "urdf") {
    r.fail("model", "'" + model + "' is neither an MJCF (.xml) nor a URDF (.urdf) file");
  }
  if (root["base_joint"]) task.base_joint = r.string(root["base_joint"], "base_joint");
  if (root["frame_skip"]) task.frame_skip = r.integer(root["frame_skip"], "frame_skip", 1);
  if (root["episode_limit"]) task.episode_limit = r.integer(root["episode_limit"], "episode_limit", 1);

  readAction(r, r.required(root, "", "action"), &task);
  readObservation(r, r.required(root, "", "observation"), &task);
  if (root["reward"]) readReward(r, root["reward"], &task);
  if (root["termination"]) readTermination(r, root["termination"], &task);
  if (root["reset"]) {
    const YAML::Node reset = root["reset"];
    r.requireMap(reset, "reset");
    r.checkKeys(reset, "reset", {"position", "velocity"});
    if (reset["position"]) task.position_noise = readNoise(r, reset["position"], "reset.position");
    if (reset["velocity"]) task.velocity_noise = readNoise(r, reset["velocity"], "reset.velocity");
  }
  task_file::readRobustness(r, root, &task);
  return task;
}

Task loadTaskFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw TaskFileError("task file '" + path + "' cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return parseTaskFile(text.str(), path);
}

Task resolveTask(const std::string& name, const std::string& task_file,
                 const std::string& task_directory) {
  if (!task_file.empty()) return loadTaskFile(task_file);
  return makeTask(name, task_directory.empty() ? defaultTaskDirectory() : task_directory);
}

}  // namespace trpo_ros
