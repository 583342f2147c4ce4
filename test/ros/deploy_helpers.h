#pragma once
/// @file deploy_helpers.h
/// Shared by the simulator / policy-node / deploy rostests: a hand-made cart-pole policy
/// that balances, freshly initialised policies of a task file, a model from MJCF text,
/// waiting with a deadline, and a main() that can
/// also write the policy file (so a .test file can create it while roslaunch parses,
/// before nodes start:
/// <param command="rosrun trpo_ros NAME_rostest --write-policy PATH"/>).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include "trpo_ros/core/atomic_file.h"
#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/sim/deployable_policy.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/task.h"

namespace trpo_ros {
namespace test {

/// urdf/cartpole.xml: the cart motor's gear, N of effort on /command per unit of control.
constexpr double kCartGear = 10.0;

/// Cart-pole linear Gaussian policy (6 parameters: 4 weights, bias, log-std) whose mean
/// u = 0.2 x + 3 theta + 0.3 xdot + 0.5 thetadot balances the pole through the 500-step
/// limit from the task's reset distribution (checked by hand: zero force falls after
/// about 30 steps). Identity normaliser; control range [-1, 1].
inline PolicyFileContents balancingCartpolePolicy() {
  const Task task = makeTask("cartpole");
  PolicyFileContents c;
  c.task = task.name;
  c.joint_names = task.observationJoints();
  c.architecture.distribution = "gaussian";
  c.architecture.observation_size = task.observationSize();
  c.architecture.action_size = task.controlSize();
  c.architecture.hidden_sizes = {};
  c.architecture.observation_clip = 10.0;
  c.theta.resize(6);
  c.theta << 0.2, 3.0, 0.3, 0.5, 0.0, -1.0;
  c.normalizer.mean = Eigen::VectorXd::Zero(4);
  c.normalizer.std = Eigen::VectorXd::Ones(4);
  c.normalizer.count = 0.0;
  c.normalizer.clip = 10.0;
  c.action_low = Eigen::VectorXd::Constant(1, -1.0);
  c.action_high = Eigen::VectorXd::Constant(1, 1.0);
  c.policy_version = 7;
  return c;
}

/// What a deployed policy's recipe names as its model: no such file exists, so a
/// controller that loaded the model would fail at start.
constexpr char kAbsentModel[] = "/nonexistent/robot_computer_has_no_model.xml";

/// A task definition (a task file's text) with its `model:` line naming kAbsentModel.
inline std::string withAbsentModel(const std::string& definition) {
  std::istringstream in(definition);
  std::string line, out;
  bool replaced = false;
  while (std::getline(in, line)) {
    if (line.rfind("model:", 0) == 0) {
      line = std::string("model: ") + kAbsentModel;
      replaced = true;
    }
    out += line + "\n";
  }
  if (!replaced) throw std::runtime_error("the task definition has no model: line");
  return out;
}

/// A freshly initialised policy of the task file `task_file` with what the learner writes
/// beside it (deployablePolicy: task, joints, control range, recipe), at `policy_version`:
/// `architecture` as given but for its sizes, the task's, its parameters drawn from `seed`.
inline PolicyFileContents freshTaskPolicy(const std::string& task_file, PolicyArchitecture architecture,
                                          std::uint64_t seed, std::uint32_t policy_version) {
  EnvironmentSettings settings;
  settings.task_file = task_file;
  const Environment environment(settings);
  architecture.observation_size = environment.task().observationSize();
  architecture.action_size = environment.task().controlSize();
  return deployablePolicy(environment, StochasticPolicy(architecture, seed), policy_version);
}

/// Gives `contents` a non-trivial normaliser (so that a controller which skipped it would
/// be seen): means evenly spaced over [mean_first, mean_last], standard deviations over
/// [std_first, std_last], as if from 100 samples.
inline void spreadNormalizer(double mean_first, double mean_last, double std_first, double std_last,
                             PolicyFileContents* contents) {
  const auto n = static_cast<Eigen::Index>(contents->normalizer.mean.size());
  contents->normalizer.mean = Eigen::VectorXd::LinSpaced(n, mean_first, mean_last);
  contents->normalizer.std = Eigen::VectorXd::LinSpaced(n, std_first, std_last);
  contents->normalizer.count = 100.0;
}

/// Spins until `done()` or `timeout` wall seconds; returns done().
template <typename Predicate>
bool spinUntil(Predicate done, double timeout) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (!done() && ros::ok() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  return done();
}

/// Spins until each of `publishers` has a subscriber and each of `subscribers` a
/// publisher, or `timeout` wall seconds; returns whether all are connected.
inline bool spinUntilConnected(const std::vector<ros::Publisher>& publishers,
                               const std::vector<ros::Subscriber>& subscribers, double timeout) {
  return spinUntil(
      [&] {
        return std::all_of(publishers.begin(), publishers.end(),
                           [](const ros::Publisher& p) { return p.getNumSubscribers() > 0; }) &&
               std::all_of(subscribers.begin(), subscribers.end(),
                           [](const ros::Subscriber& s) { return s.getNumPublishers() > 0; });
      },
      timeout);
}

/// Collects the log messages of every node from /rosout.
class LogCollector {
 public:
  explicit LogCollector(ros::NodeHandle& node)
      : subscriber_(node.subscribe("/rosout", 1000, &LogCollector::onLog, this)) {}

  /// True if node `name` logged a message at `level` (rosgraph_msgs::Log::ERROR, ...)
  /// containing every one of `parts`.
  bool has(const std::string& name, std::uint8_t level, const std::vector<std::string>& parts) const {
    for (const rosgraph_msgs::Log& log : logs_) {
      if (log.name != name || log.level != level) continue;
      bool all = true;
      for (const std::string& part : parts) all = all && log.msg.find(part) != std::string::npos;
      if (all) return true;
    }
    return false;
  }
  std::size_t size() const { return logs_.size(); }
  const ros::Subscriber& subscriber() const { return subscriber_; }

 private:
  void onLog(const rosgraph_msgs::Log::ConstPtr& log) { logs_.push_back(*log); }

  ros::Subscriber subscriber_;
  std::vector<rosgraph_msgs::Log> logs_;
};

/// A MuJoCo model from MJCF text (written to a temporary file: MuJoCo 2.2 loads files);
/// nullptr, with a test failure showing MuJoCo's message, if it does not load.
inline mjModel* loadModelText(const std::string& xml) {
  const std::string path = "/tmp/trpo_test_model_" + std::to_string(getpid()) + ".xml";
  std::ofstream(path) << xml;
  char error[1000] = "";
  mjModel* model = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  std::remove(path.c_str());
  EXPECT_NE(model, nullptr) << error;
  return model;
}

/// Spins for `seconds` wall seconds.
inline void spinFor(double seconds) {
  spinUntil([] { return false; }, seconds);
}

/// A test's own policy files: option ("--write-ant-policy") -> the file's contents.
using PolicyWriters = std::vector<std::pair<std::string, std::function<PolicyFileContents()>>>;

/// main() of a rostest gtest node; removes the files named by ~policy and ~bad_policy at
/// the end. Instead of testing, `OPTION PATH` for one of `writers` (checked first)
/// writes that policy to PATH, `--write-policy PATH` writes balancingCartpolePolicy(),
/// and `--write-truncated-policy PATH` the same file without its last 10 bytes (a
/// malformed file); each prints PATH and exits.
inline int testMain(int argc, char** argv, const char* node_name, const PolicyWriters& writers = {}) {
  for (const auto& [option, contents] : writers) {
    if (argc == 3 && std::string(argv[1]) == option) {
      savePolicyFile(argv[2], contents());
      std::cout << argv[2];
      return 0;
    }
  }
  if (argc == 3 && std::string(argv[1]) == "--write-policy") {
    savePolicyFile(argv[2], balancingCartpolePolicy());
    std::cout << argv[2];
    return 0;
  }
  if (argc == 3 && std::string(argv[1]) == "--write-truncated-policy") {
    std::vector<std::uint8_t> bytes = encodePolicyFile(balancingCartpolePolicy());
    bytes.resize(bytes.size() - 10);
    writeFileAtomically(argv[2], bytes);
    std::cout << argv[2];
    return 0;
  }
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, node_name);
  ros::NodeHandle node;  // keeps the node up for the whole run
  const int result = RUN_ALL_TESTS();
  // The policy files the .test file wrote for this run (~policy, ~bad_policy).
  ros::NodeHandle private_node("~");
  for (const char* name : {"policy", "bad_policy"}) {
    std::string path;
    if (private_node.getParam(name, path)) std::remove(path.c_str());
  }
  return result;
}

}  // namespace test
}  // namespace trpo_ros
