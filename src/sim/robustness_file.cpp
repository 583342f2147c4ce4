// The task file's sim-to-real keys (config/tasks.md "Randomisation, noise, delay and
// pushes"): checked here as far as the file allows; names are checked against the model
// when an Environment binds them (domain_randomization.cpp, disturbances.cpp).

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "task_file_reader.h"

namespace trpo_ros {
namespace task_file {

namespace {

/// A limit as the messages show it: 100, 1 (std::to_string would give 100.000000).
std::string limitText(double limit) {
  std::ostringstream text;
  text << limit;
  return text.str();
}

struct RandomizationType {
  const char* name;
  RandomizedQuantity quantity;
  const char* elements;  ///< the key naming its elements
};

const std::vector<RandomizationType> kRandomizationTypes = {
    {"body_mass", RandomizedQuantity::kBodyMass, "bodies"},
    {"body_added_mass", RandomizedQuantity::kBodyAddedMass, "bodies"},
    {"body_com_offset", RandomizedQuantity::kBodyComOffset, "bodies"},
    {"geom_friction", RandomizedQuantity::kGeomFriction, "geoms"},
    {"joint_damping", RandomizedQuantity::kJointDamping, "joints"},
    {"joint_armature", RandomizedQuantity::kJointArmature, "joints"},
    {"actuator_strength", RandomizedQuantity::kActuatorStrength, "actuators"},
    {"pd_stiffness", RandomizedQuantity::kPdStiffness, "actuators"},
    {"pd_damping", RandomizedQuantity::kPdDamping, "actuators"},
};

const std::vector<std::string> kAxisNames = {"x", "y", "z"};

std::vector<std::string> randomizationTypeNames() {
  std::vector<std::string> names;
  for (const RandomizationType& type : kRandomizationTypes) names.emplace_back(type.name);
  return names;
}

// `all`, or a list of names (checked against the model when bound).
std::vector<std::string> elementNames(const Reader& r, const YAML::Node& node, const std::string& key) {
  if (node.IsScalar() && node.as<std::string>() == "all") return {};
  if (node.IsScalar()) r.fail(key, "expected 'all' or a list of names, got '" + node.as<std::string>() + "'");
  return r.strings(node, key);
}

void readRandomization(const Reader& r, const YAML::Node& list, Task* task) {
  const std::string key = "randomization";
  r.requireSequence(list, key);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string k = Reader::index(key, i);
    const YAML::Node item = list[i];
    r.requireMap(item, k);
    const std::string type_name =
        r.choice(r.required(item, k, "type"), k + ".type", randomizationTypeNames());
    const RandomizationType& type = *std::find_if(
        kRandomizationTypes.begin(), kRandomizationTypes.end(),
        [&](const RandomizationType& t) { return type_name == t.name; });
    r.checkKeys(item, k, {"type", type.elements, "range", "distribution", "per_element"});
    RandomizationTerm term;
    term.quantity = type.quantity;
    term.key = k;
    const std::string elements = type.elements;
    term.names = elementNames(r, r.required(item, k, elements), k + "." + elements);
    std::tie(term.low, term.high) = r.closedRange(r.required(item, k, "range"), k + ".range");
    if (term.isScale() && !(term.low > 0.0)) {
      r.fail(k + ".range", "a scale must be > 0, got low " + std::to_string(term.low));
    }
    if (term.isScale() && term.high > kMaxRobotScale) {
      r.fail(k + ".range", "a scale must be at most " + limitText(kMaxRobotScale) +
                               " (no robot is its model scaled further), got high " + std::to_string(term.high));
    }
    if (item["distribution"]) {
      const std::string distribution =
          r.choice(item["distribution"], k + ".distribution", {"uniform", "log_uniform"});
      term.distribution =
          distribution == "uniform" ? DrawDistribution::kUniform : DrawDistribution::kLogUniform;
      if (term.distribution == DrawDistribution::kLogUniform && !(term.low > 0.0)) {
        r.fail(k + ".distribution", "log_uniform needs a range above 0");
      }
    }
    if (item["per_element"]) term.per_element = r.boolean(item["per_element"], k + ".per_element");
    const bool pd = term.quantity == RandomizedQuantity::kPdStiffness ||
                    term.quantity == RandomizedQuantity::kPdDamping;
    if (pd && task->action_mode != ActionMode::kPosition) {
      r.fail(k + ".type", type_name + " needs action.mode position (PD gains)");
    }
    if (type.elements == std::string("actuators")) {
      for (std::size_t n = 0; n < term.names.size(); ++n) {
        if (std::find(task->actuators.begin(), task->actuators.end(), term.names[n]) ==
            task->actuators.end()) {
          r.fail(Reader::index(k + ".actuators", n), "'" + term.names[n] +
                                                         "' is not one of the task's actuators: " +
                                                         joinNames(task->actuators));
        }
      }
    }
    task->robustness.randomization.push_back(term);
  }
}

bool isJointType(const std::string& type) {
  return type == "joint_position" || type == "joint_velocity";
}


void readObservationNoise(const Reader& r, const YAML::Node& list, Task* task) {
  const std::string key = "observation_noise";
  r.requireSequence(list, key);
  std::vector<std::string> observed_types;
  for (const ObservationEntry& entry : task->observation) {
    const std::string type = observationTypeName(entry.quantity);
    if (type != "last_action" &&
        std::find(observed_types.begin(), observed_types.end(), type) == observed_types.end()) {
      observed_types.push_back(type);
    }
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string k = Reader::index(key, i);
    const YAML::Node item = list[i];
    r.requireMap(item, k);
    ObservationNoiseTerm term;
    term.key = k;
    if (item["type"] && item["index"]) r.fail(k, "give type or index, not both");
    if (item["index"]) {
      r.checkKeys(item, k, {"index", "scale", "distribution"});
      term.index = r.integer(item["index"], k + ".index", 0);
      if (term.index >= task->observationSize()) {
        r.fail(k + ".index", std::to_string(term.index) + " is past the observation's " +
                                 std::to_string(task->observationSize()) + " entries");
      }
      const ObservationEntry& entry = task->observation[static_cast<std::size_t>(term.index)];
      if (entry.lag > 0 || entry.quantity == Quantity::kLastAction) {
        r.fail(k + ".index", "entry " + std::to_string(term.index) + " (" + entry.key +
                                 ") is a past value or the last action: noise is added to a "
                                 "sensor's current reading (its history keeps it)");
      }
    } else if (item["type"]) {
      const bool joints = item["joints"].IsDefined();
      r.checkKeys(item, k, {"type", "joints", "scale", "distribution"});
      if (observed_types.empty()) r.fail(k + ".type", "the observation has no sensor entry");
      term.type = r.choice(item["type"], k + ".type", observed_types);
      if (joints) {
        if (!isJointType(term.type)) r.fail(k + ".joints", "only with joint_position or joint_velocity");
        term.joints = r.strings(item["joints"], k + ".joints");
        for (std::size_t j = 0; j < term.joints.size(); ++j) {
          const bool observed = std::any_of(
              task->observation.begin(), task->observation.end(), [&](const ObservationEntry& e) {
                return observationTypeName(e.quantity) == term.type && e.name == term.joints[j];
              });
          if (!observed) {
            r.fail(Reader::index(k + ".joints", j),
                   "joint '" + term.joints[j] + "' is not observed as " + term.type);
          }
        }
      }
    } else {
      r.fail(k, "needs type (an observation type) or index (an observation entry)");
    }
    const std::string distribution =
        item["distribution"] ? r.choice(item["distribution"], k + ".distribution", {"uniform", "normal"})
                             : std::string("uniform");
    term.normal = distribution == "normal";
    term.scale = r.positive(r.required(item, k, "scale"), k + ".scale");
    task->robustness.observation_noise.push_back(term);
  }
}

void readPerturbation(const Reader& r, const YAML::Node& list, Task* task) {
  const std::string key = "perturbation";
  r.requireSequence(list, key);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string k = Reader::index(key, i);
    const YAML::Node item = list[i];
    r.requireMap(item, k);
    PushTerm term;
    term.key = k;
    const std::string type = r.choice(r.required(item, k, "type"), k + ".type", {"velocity", "force"});
    term.kind = type == "velocity" ? PushKind::kVelocity : PushKind::kForce;
    if (term.kind == PushKind::kVelocity) {
      r.checkKeys(item, k, {"type", "body", "axes", "range", "interval"});
    } else {
      r.checkKeys(item, k, {"type", "body", "axes", "range", "interval", "duration"});
      term.duration = r.positive(r.required(item, k, "duration"), k + ".duration");
    }
    term.body = r.string(r.required(item, k, "body"), k + ".body");
    if (item["axes"]) {
      const std::vector<std::string> axes = r.strings(item["axes"], k + ".axes");
      term.axes.clear();
      for (std::size_t a = 0; a < axes.size(); ++a) {
        r.choice(item["axes"][a], Reader::index(k + ".axes", a), kAxisNames);
        const int axis = static_cast<int>(std::find(kAxisNames.begin(), kAxisNames.end(), axes[a]) -
                                          kAxisNames.begin());
        if (std::find(term.axes.begin(), term.axes.end(), axis) != term.axes.end()) {
          r.fail(Reader::index(k + ".axes", a), "axis '" + axes[a] + "' is listed twice");
        }
        term.axes.push_back(axis);
      }
    }
    std::tie(term.low, term.high) = r.closedRange(r.required(item, k, "range"), k + ".range");
    const bool velocity = term.kind == PushKind::kVelocity;
    const double largest = velocity ? kMaxPushSpeed : kMaxPushForce;
    if (std::max(-term.low, term.high) > largest) {
      r.fail(k + ".range", "a push must be at most " + limitText(largest) +
                               (velocity ? " m/s" : " N") + " either way, got [" +
                               limitText(term.low) + ", " + limitText(term.high) + "]");
    }
    std::tie(term.interval_low, term.interval_high) =
        r.closedRange(r.required(item, k, "interval"), k + ".interval");
    if (!(term.interval_low > 0.0)) {
      r.fail(k + ".interval", "the time between pushes must be > 0 s, got low " +
                                  std::to_string(term.interval_low));
    }
    task->robustness.perturbation.push_back(term);
  }
}

void readDelay(const Reader& r, const YAML::Node& node, const std::string& key, DelayRange* delay) {
  std::tie(delay->low, delay->high) = r.closedRange(node, key);
  if (delay->low < 0.0) r.fail(key, "a delay must be >= 0 s, got low " + std::to_string(delay->low));
  if (delay->high > kMaxRobotDelaySeconds) {
    r.fail(key, "a delay must be at most " + limitText(kMaxRobotDelaySeconds) + " s (a robot's latency), got high " +
                    std::to_string(delay->high));
  }
  delay->enabled = true;
}

}  // namespace

void readRobustness(const Reader& r, const YAML::Node& root, Task* task) {
  if (root["randomization"]) readRandomization(r, root["randomization"], task);
  if (root["observation_noise"]) readObservationNoise(r, root["observation_noise"], task);
  if (root["action_delay"]) readDelay(r, root["action_delay"], "action_delay", &task->robustness.action_delay);
  if (root["observation_delay"]) {
    readDelay(r, root["observation_delay"], "observation_delay", &task->robustness.observation_delay);
  }
  if (root["perturbation"]) readPerturbation(r, root["perturbation"], task);
}

}  // namespace task_file
}  // namespace trpo_ros
