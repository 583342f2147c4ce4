// policy_node as a controller: a 200 Hz joint-state stream is decimated to the 50 Hz
// control rate, commands are the policy's mean action in newtons (gear x control, the
// layout naming the actuator) with joints in any order, the
// watchdog commands zero effort while joint states are stale, and a new policy on
// /policy replaces the running one.
#include <cstdio>
#include <vector>

#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>

#include "trpo_ros/ros/policy_conversions.h"

#include "deploy_helpers.h"

namespace trpo_ros {
namespace {

class PolicyNodeTest : public testing::Test {
 protected:
  void SetUp() override {
    std::string file;
    ASSERT_TRUE(node_.getParam("/policy_node_test/policy", file));
    contents_ = loadPolicyFile(file);
    states_ = node_.advertise<sensor_msgs::JointState>("/joint_states", 1000);
    policy_ = node_.advertise<PolicyParams>("/policy", 1, true);
    commands_ = node_.subscribe<std_msgs::Float64MultiArray>(
        "/command", 1000, [this](const std_msgs::Float64MultiArray::ConstPtr& m) {
          received_.push_back(m->data);
          layout_ = m->layout;
          received_at_.push_back(ros::WallTime::now().toSec());
        });
    ASSERT_TRUE(test::spinUntil(
        [&] { return states_.getNumSubscribers() > 0 && commands_.getNumPublishers() > 0; }, 20.0));
    // Stale until a joint state arrives, the watchdog commands zeros: make the node fresh.
    // Stamped a second back, so that a test's first state (stamped now) is not
    // decimated as falling in the same control period.
    states_.publish(state(0, ros::Time::now() - ros::Duration(1.0)));
    // Its answer comes after any zero the watchdog sent before (one connection, in order).
    ASSERT_TRUE(test::spinUntil([&] { return !received_.empty() && received_.back()[0] != 0.0; }, 5.0));
    received_.clear();
    received_at_.clear();
  }

  /// A cart-pole joint state k of a fixed trajectory, stamped `stamp`.
  static sensor_msgs::JointState state(int k, ros::Time stamp, bool reversed = false) {
    sensor_msgs::JointState s;
    s.header.stamp = stamp;
    const double x = 0.3 * std::sin(0.1 * k), theta = 0.05 * std::cos(0.13 * k);
    const double xd = 0.2 * std::cos(0.07 * k), thetad = -0.1 * std::sin(0.11 * k);
    s.name = {"cart_joint", "pole_joint"};
    s.position = {x, theta};
    s.velocity = {xd, thetad};
    if (reversed) {
      s.name = {"pole_joint", "cart_joint"};
      s.position = {theta, x};
      s.velocity = {thetad, xd};
    }
    return s;
  }

  /// The command `contents` gives for `s` (the test's own evaluation of the policy).
  static double expected(const PolicyFileContents& contents, const sensor_msgs::JointState& s) {
    StochasticPolicy policy = makePolicy(contents);
    const Task task = makeTask(contents.task);
    Eigen::VectorXd observation, action(1);
    task.observationFromJoints(s.name, Eigen::Map<const Eigen::VectorXd>(s.position.data(), 2),
                               Eigen::Map<const Eigen::VectorXd>(s.velocity.data(), 2),
                               &observation);
    policy.meanAction(observation, action);
    return test::kCartGear * std::min(1.0, std::max(-1.0, action(0)));
  }

  /// Publishes `s` and waits for the answer, skipping the watchdog's zero efforts that
  /// precede it when the node was stale; returns it.
  double answer(const sensor_msgs::JointState& s) {
    const std::size_t before = received_.size();
    states_.publish(s);
    EXPECT_TRUE(test::spinUntil(
        [&] { return received_.size() > before && received_.back().at(0) != 0.0; }, 5.0));
    return received_.size() > before ? received_.back().at(0) : std::nan("");
  }

  ros::NodeHandle node_;
  PolicyFileContents contents_;
  ros::Publisher states_, policy_;
  ros::Subscriber commands_;
  std::vector<std::vector<double>> received_;
  std::vector<double> received_at_;
  std_msgs::MultiArrayLayout layout_;  ///< of the last command
};

TEST_F(PolicyNodeTest, CommandsAreTheMeanActionWithJointsInAnyOrder) {
  const ros::Time t0 = ros::Time::now();
  for (int k = 0; k < 20; ++k) {
    const ros::Time stamp = t0 + ros::Duration(0.02 * k);
    const bool reversed = k % 2 == 1;
    const sensor_msgs::JointState s = state(k, stamp, reversed);
    EXPECT_EQ(answer(s), expected(contents_, s)) << "state " << k;
  }
  ASSERT_EQ(layout_.dim.size(), 1u);
  EXPECT_EQ(layout_.dim[0].label, "cart_force");
  EXPECT_EQ(layout_.dim[0].size, 1u);
}

TEST_F(PolicyNodeTest, FastJointStatesAreDecimatedToTheControlRate) {
  // 200 joint states stamped 5 ms apart (1 s at 200 Hz), four per control period. After
  // each four the test waits for that period's command, so that the node's queue never
  // overflows on a loaded machine: the count depends on the stamps only.
  const ros::Time t0 = ros::Time::now() + ros::Duration(1.0);
  std::vector<sensor_msgs::JointState> sent;
  for (int k = 0; k < 200; ++k) {
    sent.push_back(state(k, t0 + ros::Duration(0.005 * k)));
    states_.publish(sent.back());
    if (k % 4 == 3) {
      const std::size_t period = static_cast<std::size_t>(k / 4);
      test::spinUntil([&] { return received_.size() >= period + 1; }, 2.0);
    }
  }
  // A last state in the next control period: once its command is here, so is every
  // command before it (one connection, in order).
  const sensor_msgs::JointState last = state(1000, t0 + ros::Duration(1.015));
  states_.publish(last);
  ASSERT_TRUE(test::spinUntil(
      [&] { return !received_.empty() && received_.back().at(0) == expected(contents_, last); },
      10.0));
  received_.pop_back();
  // The watchdog stays quiet (states are fresh): every command answers a state.
  std::size_t answered = 0;
  for (const std::vector<double>& c : received_) {
    for (const sensor_msgs::JointState& s : sent) {
      if (c.at(0) == expected(contents_, s)) {
        ++answered;
        break;
      }
    }
  }
  std::printf("200 joint states over 1 s of stamps -> %zu commands (%zu match a state)\n",
              received_.size(), answered);
  EXPECT_GE(received_.size(), 49u);
  EXPECT_LE(received_.size(), 52u);
  EXPECT_EQ(answered, received_.size());
}

TEST_F(PolicyNodeTest, WatchdogCommandsZeroEffortWhileJointStatesAreStale) {
  const ros::Time t0 = ros::Time::now();
  for (int k = 0; k < 10; ++k) {
    // Stamped two control periods apart: each one answered, none decimated.
    EXPECT_NE(answer(state(k, t0 + ros::Duration(0.04 * k))), 0.0);
  }
  // No joint states: after watchdog_timeout (0.3 s) zero effort at the control rate.
  received_.clear();
  received_at_.clear();
  ASSERT_TRUE(test::spinUntil([&] { return received_.size() > 20; }, 20.0)) << "no zero commands";
  for (const std::vector<double>& c : received_) EXPECT_EQ(c, std::vector<double>{0.0});
  const double rate = (received_.size() - 1) / (received_at_.back() - received_at_.front());
  std::printf("watchdog: %zu zero commands, %.1f Hz\n", received_.size(), rate);
  // Fresh joint states: control resumes.
  EXPECT_NE(answer(state(3, ros::Time::now())), 0.0);
}

TEST_F(PolicyNodeTest, ANewPolicyOnTheTopicReplacesTheRunningOne) {
  const sensor_msgs::JointState s0 = state(5, ros::Time::now());
  const double old_command = answer(s0);
  EXPECT_EQ(old_command, expected(contents_, s0));

  PolicyFileContents other = contents_;
  other.theta.head(4) *= -0.5;  // a different (valid) policy
  other.policy_version = 8;
  policy_.publish(toMsg(other));
  // Answers with the old policy until the new one has arrived (latched: it will). The
  // states are two control periods apart, so none is decimated.
  double new_command = old_command;
  int attempt = 0;
  ASSERT_TRUE(test::spinUntil(
      [&] {
        const sensor_msgs::JointState s1 =
            state(5, s0.header.stamp + ros::Duration(0.04 * ++attempt));
        new_command = answer(s1);
        return new_command == expected(other, s1);
      },
      10.0))
      << "still answers " << new_command;
  EXPECT_NE(new_command, old_command);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "policy_node_test"); }
