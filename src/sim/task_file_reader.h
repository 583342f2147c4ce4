#pragma once
/// @file task_file_reader.h
/// Internal to the task-file parser (task_file.cpp, robustness_file.cpp): checked reads of
/// YAML nodes that report every problem as "task file 'F': KEY: PROBLEM" (TaskFileError).

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "trpo_ros/sim/task_file.h"

namespace trpo_ros {
namespace task_file {

// Checks one YAML document and reports problems as "task file 'F': KEY: PROBLEM".
class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw TaskFileError("task file '" + path_ + "': " + (key.empty() ? "" : key + ": ") + problem);
  }

  void requireMap(const YAML::Node& node, const std::string& key) const {
    if (!node.IsMap()) fail(key, "expected a map of keys, got " + describe(node));
  }
  void requireSequence(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence()) fail(key, "expected a list, got " + describe(node));
  }

  // Unknown keys are errors (a typo would otherwise silently keep a default).
  void checkKeys(const YAML::Node& node, const std::string& key,
                 const std::vector<std::string>& allowed) const {
    for (const auto& item : node) {
      const std::string name = item.first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        fail(child(key, name), "unknown key; valid keys here: " + joinNames(allowed));
      }
    }
  }

  YAML::Node required(const YAML::Node& map, const std::string& key, const std::string& name) const {
    const YAML::Node node = map[name];
    if (!node) fail(child(key, name), "missing (required)");
    return node;
  }

  std::string string(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected a name (text), got " + describe(node));
    const std::string value = node.as<std::string>();
    if (value.empty()) fail(key, "empty name");
    return value;
  }

  std::string choice(const YAML::Node& node, const std::string& key,
                     const std::vector<std::string>& valid) const {
    const std::string value = string(node, key);
    if (std::find(valid.begin(), valid.end(), value) == valid.end()) {
      fail(key, "'" + value + "' is not one of: " + joinNames(valid));
    }
    return value;
  }

  std::vector<std::string> strings(const YAML::Node& node, const std::string& key) const {
    requireSequence(node, key);
    if (node.size() == 0) fail(key, "empty list");
    std::vector<std::string> values;
    for (std::size_t i = 0; i < node.size(); ++i) values.push_back(string(node[i], index(key, i)));
    return values;
  }

  // A number; infinities only where `allow_infinite` (ranges, clips). NaN never.
  double number(const YAML::Node& node, const std::string& key, bool allow_infinite = false) const {
    if (!node.IsScalar()) fail(key, "expected a number, got " + describe(node));
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a number, got '" + node.as<std::string>() + "'");
    }
    if (std::isnan(value)) fail(key, "not a number (NaN)");
    if (std::isinf(value) && !allow_infinite) fail(key, "must be finite, got " + node.as<std::string>());
    return value;
  }

  double positive(const YAML::Node& node, const std::string& key, bool allow_infinite = false) const {
    const double value = number(node, key, allow_infinite);
    if (!(value > 0.0)) fail(key, "must be > 0, got " + node.as<std::string>());
    return value;
  }

  double nonNegative(const YAML::Node& node, const std::string& key) const {
    const double value = number(node, key);
    if (value < 0.0) fail(key, "must be >= 0, got " + node.as<std::string>());
    return value;
  }

  int integer(const YAML::Node& node, const std::string& key, int minimum) const {
    const double value = number(node, key);
    if (value != std::floor(value) || value < minimum || value > 1e9) {
      fail(key, "expected an integer >= " + std::to_string(minimum) + ", got " +
                    node.as<std::string>());
    }
    return static_cast<int>(value);
  }

  bool boolean(const YAML::Node& node, const std::string& key) const {
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
      fail(key, "expected true or false, got " + describe(node));
    }
    return value;
  }

  // [low, high] with low < high; .inf / -.inf for no limit.
  std::pair<double, double> range(const YAML::Node& node, const std::string& key) const {
    requireSequence(node, key);
    if (node.size() != 2) fail(key, "expected [low, high], got " + std::to_string(node.size()) + " entries");
    const double low = number(node[0], index(key, 0), true);
    const double high = number(node[1], index(key, 1), true);
    if (!(low < high)) fail(key, "low must be < high, got [" + node[0].as<std::string>() + ", " +
                                     node[1].as<std::string>() + "]");
    return {low, high};
  }

  // [low, high] with low <= high, both finite (low == high: a fixed value).
  std::pair<double, double> closedRange(const YAML::Node& node, const std::string& key) const {
    requireSequence(node, key);
    if (node.size() != 2) fail(key, "expected [low, high], got " + std::to_string(node.size()) + " entries");
    const double low = number(node[0], index(key, 0));
    const double high = number(node[1], index(key, 1));
    if (low > high) fail(key, "low must be <= high, got [" + node[0].as<std::string>() + ", " +
                                  node[1].as<std::string>() + "]");
    return {low, high};
  }

  static std::string child(const std::string& key, const std::string& name) {
    return key.empty() ? name : key + "." + name;
  }
  static std::string index(const std::string& key, std::size_t i) {
    return key + "[" + std::to_string(i) + "]";
  }

  const std::string& path() const { return path_; }

 private:
  static std::string describe(const YAML::Node& node) {
    if (!node || node.IsNull()) return "nothing";
    if (node.IsSequence()) return "a list";
    if (node.IsMap()) return "a map";
    return "'" + node.as<std::string>() + "'";
  }

  std::string path_;
};

/// Reads the sim-to-real keys of a task file's root (randomization, observation_noise,
/// action_delay, perturbation) into task->robustness; the observation must be read first.
void readRobustness(const Reader& r, const YAML::Node& root, Task* task);

}  // namespace task_file
}  // namespace trpo_ros
