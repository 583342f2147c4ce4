#pragma once
/// @file parameters.h
/// Reading a node's private parameters into its settings struct: a parameter that is
/// set with the wrong type is an error (ros::NodeHandle::param would silently keep the
/// default), and names that were never read (a typo in a config file) can be listed.

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <ros/ros.h>

namespace trpo_ros {

/// Reads parameters of one namespace and remembers which names were read.
class ParameterReader {
 public:
  explicit ParameterReader(const ros::NodeHandle& node) : node_(node) {}

  /// Sets *value from the parameter `name` (relative to the node's namespace, e.g.
  /// "trpo/max_kl") if it exists; leaves the default otherwise.
  /// @throws std::invalid_argument if it exists with a type that does not convert to T
  ///         (integers convert to double, nothing else converts).
  template <typename T>
  void read(const std::string& name, T* value) {
    read_.insert(node_.resolveName(name));
    if (!node_.hasParam(name)) return;
    T parsed;
    if (!node_.getParam(name, parsed)) {
      throw std::invalid_argument("parameter " + node_.resolveName(name) +
                                  " has the wrong type (see the config files for each knob)");
    }
    *value = parsed;
  }

  /// Logs a warning for each parameter of unread() (a typo in a launch or config file).
  void warnUnread() const {
    for (const std::string& name : unread()) {
      ROS_WARN_STREAM("parameter " << name << " is not a setting of " << ros::this_node::getName()
                                   << " (ignored; a typo in the config?)");
    }
  }

  /// Parameters in the node's namespace (and below) that were never read.
  std::vector<std::string> unread() const {
    std::vector<std::string> names, unread;
    ros::param::getParamNames(names);
    const std::string prefix = node_.getNamespace() + "/";
    for (const std::string& name : names) {
      if (name.compare(0, prefix.size(), prefix) == 0 && !read_.count(name)) {
        unread.push_back(name);
      }
    }
    return unread;
  }

 private:
  ros::NodeHandle node_;
  std::set<std::string> read_;
};

}  // namespace trpo_ros
