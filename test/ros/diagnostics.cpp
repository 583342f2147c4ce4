// /diagnostics: each node's status appears with its keys; the controller's watchdog
// state follows the joint states; rejected joint states and commands are counted.
#include <map>
#include <mutex>
#include <set>
#include <string>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/SetBool.h>

#include "deploy_helpers.h"

namespace trpo_ros {
namespace {

using diagnostic_msgs::DiagnosticStatus;

constexpr char kSimulator[] = "simulator: simulation";
constexpr char kController[] = "controller: controller";
constexpr char kLearner[] = "learner: training";

/// The latest status of each name on /diagnostics.
class Diagnostics {
 public:
  explicit Diagnostics(ros::NodeHandle& node)
      : subscriber_(node.subscribe("/diagnostics", 100, &Diagnostics::onArray, this)) {}

  bool has(const std::string& name) const { return latest_.count(name) > 0; }
  const DiagnosticStatus& latest(const std::string& name) const { return latest_.at(name); }
  std::string value(const std::string& name, const std::string& key) const {
    for (const auto& entry : latest(name).values) {
      if (entry.key == key) return entry.value;
    }
    return "<missing key " + key + ">";
  }
  std::set<std::string> keys(const std::string& name) const {
    std::set<std::string> keys;
    for (const auto& entry : latest(name).values) keys.insert(entry.key);
    return keys;
  }
  /// Forgets what arrived, so the next wait sees only new reports.
  void clear() { latest_.clear(); }

 private:
  void onArray(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    for (const auto& status : msg->status) latest_[status.name] = status;
  }
  ros::Subscriber subscriber_;
  std::map<std::string, DiagnosticStatus> latest_;
};

void expectKeys(const Diagnostics& d, const std::string& name, const std::set<std::string>& keys) {
  const std::set<std::string> have = d.keys(name);
  for (const std::string& key : keys) EXPECT_TRUE(have.count(key)) << name << " lacks " << key;
}

TEST(Diagnostics, EveryNodeReportsItsKeysAndTheWatchdogFollowsTheJointStates) {
  ros::NodeHandle node;
  Diagnostics d(node);
  ASSERT_TRUE(test::spinUntil(
      [&] {
        // Stepping in lockstep for a while (the first reports may precede the first step).
        return d.has(kSimulator) && d.has(kLearner) && d.has(kController) &&
               d.latest(kController).level == DiagnosticStatus::OK &&
               std::stoull(d.value(kSimulator, "steps")) > 100 &&
               std::stod(d.value(kSimulator, "achieved real-time factor")) > 0.0;
      },
      60.0))
      << "simulator " << d.has(kSimulator) << ", learner " << d.has(kLearner)
      << ", controller " << d.has(kController);

  expectKeys(d, kSimulator,
             {"task", "state", "target real-time factor", "achieved real-time factor",
              "steps per second", "steps", "episodes", "commands received", "rejected commands",
              "lockstep", "lockstep waits", "lockstep timeouts", "lockstep wait seconds"});
  expectKeys(d, kController,
             {"policy version", "task", "target rate", "achieved rate", "watchdog",
              "seconds since good joint state", "joint states received", "rejected joint states",
              "commands published", "zero-effort commands", "non-finite actions",
              "rejected policies", "last rejection"});
  expectKeys(d, kLearner,
             {"iteration", "policy version", "environment steps", "last mean return",
              "last update", "seconds since last update", "workers answering",
              "workers registered", "consecutive failed iterations", "max failed iterations",
              "last error"});
  EXPECT_EQ(d.value(kController, "policy version"), "7");
  EXPECT_EQ(d.value(kController, "task"), "cartpole");
  EXPECT_EQ(d.value(kController, "watchdog"), "ok");
  EXPECT_EQ(d.value(kSimulator, "state"), "running");
  EXPECT_EQ(d.value(kSimulator, "lockstep"), "True");
  EXPECT_EQ(d.value(kLearner, "iteration"), "0");
  EXPECT_EQ(d.value(kLearner, "last update"), "never");
  EXPECT_EQ(d.latest(kLearner).level, DiagnosticStatus::OK);
  // Measured rates (about 50 Hz and 1 on a quiet machine, cart-pole dt 0.02 s; a loaded
  // one slows the lockstep down).
  EXPECT_GT(std::stod(d.value(kController, "achieved rate")), 0.0);
  EXPECT_GT(std::stod(d.value(kSimulator, "achieved real-time factor")), 0.0);
  // At real time the command comes before the next step is due: no step had to wait
  // long enough to time out (~command_timeout 1 s).
  EXPECT_EQ(d.value(kSimulator, "lockstep timeouts"), "0");

  // Rejected inputs are counted: a joint state naming an unknown joint, and a command
  // of the wrong size.
  ros::Publisher states = node.advertise<sensor_msgs::JointState>("/joint_states", 1);
  ros::Publisher commands = node.advertise<std_msgs::Float64MultiArray>("/command", 1);
  ASSERT_TRUE(test::spinUntil(
      [&] { return states.getNumSubscribers() > 0 && commands.getNumSubscribers() > 0; }, 30.0));
  sensor_msgs::JointState bad_state;
  bad_state.name = {"no_such_joint"};
  bad_state.position = {0.0};
  bad_state.velocity = {0.0};
  std_msgs::Float64MultiArray bad_command;
  bad_command.data = {1.0, 2.0, 3.0};
  d.clear();
  ASSERT_TRUE(test::spinUntil(
      [&] {
        // Published again until counted (the first may precede the connection).
        states.publish(bad_state);
        commands.publish(bad_command);
        test::spinFor(0.1);
        return d.has(kController) && d.has(kSimulator) &&
               d.value(kController, "rejected joint states") != "0" &&
               d.value(kSimulator, "rejected commands") != "0";
      },
      30.0));
  EXPECT_NE(d.value(kController, "last rejection").find("unknown joint 'no_such_joint'"),
            std::string::npos)
      << d.value(kController, "last rejection");

  // Joint states stop (simulator paused): the watchdog trips, and the status says so.
  std_srvs::SetBool pause;
  pause.request.data = true;
  ASSERT_TRUE(ros::service::waitForService("/simulator/pause", ros::Duration(30.0)));
  ASSERT_TRUE(ros::service::call("/simulator/pause", pause));
  d.clear();
  ASSERT_TRUE(test::spinUntil(
      [&] { return d.has(kController) && d.latest(kController).level == DiagnosticStatus::ERROR; },
      30.0));
  EXPECT_EQ(d.value(kController, "watchdog"), "tripped: zero effort");
  EXPECT_NE(d.latest(kController).message.find("watchdog: no good joint state"), std::string::npos)
      << d.latest(kController).message;
  EXPECT_NE(d.value(kController, "zero-effort commands"), "0");
  // A report made before the pause may still be on its way: wait for the next ones.
  EXPECT_TRUE(test::spinUntil(
      [&] { return d.has(kSimulator) && d.value(kSimulator, "state") == "paused"; }, 10.0))
      << (d.has(kSimulator) ? d.value(kSimulator, "state") : "no simulator status");

  // Joint states again: OK again.
  pause.request.data = false;
  ASSERT_TRUE(ros::service::call("/simulator/pause", pause));
  d.clear();
  ASSERT_TRUE(test::spinUntil(
      [&] { return d.has(kController) && d.latest(kController).level == DiagnosticStatus::OK; },
      30.0))
      << (d.has(kController) ? d.latest(kController).message : "no status");
  EXPECT_EQ(d.value(kController, "watchdog"), "ok");
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "diagnostics_test"); }
