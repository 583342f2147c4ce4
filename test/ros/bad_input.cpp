// Bad input: wrong-size and NaN commands, a SimState of the wrong size (and other bad
// states), unknown / missing joints and non-finite joint states, a malformed policy
// message (a malformed policy file stops the node instead: process_lifecycle.test).
// Each is rejected with an error that names the problem (read back from /rosout), and
// the node still serves good input afterwards.
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>

#include "trpo_ros/ros/sim_state_conversions.h"
#include <trpo_ros/GetState.h>
#include <trpo_ros/SetState.h>
#include <trpo_ros/Step.h>

#include "trpo_ros/ros/policy_conversions.h"

#include "deploy_helpers.h"

namespace trpo_ros {
namespace {

using rosgraph_msgs::Log;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Errors from one call site are throttled to one per second: cases that expect the same
// message wait this long first.
constexpr double kThrottle = 1.1;

class BadInputTest : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(ros::service::waitForService("/simulator/set_state", ros::Duration(20.0)));
    step_ = node_.serviceClient<Step>("/simulator/step");
    get_state_ = node_.serviceClient<GetState>("/simulator/get_state");
    set_state_ = node_.serviceClient<SetState>("/simulator/set_state");
    command_ = node_.advertise<std_msgs::Float64MultiArray>("/command", 10);
    joint_states_ = node_.advertise<sensor_msgs::JointState>("/bad_input/joint_states", 10);
    policy_ = node_.advertise<PolicyParams>("/bad_input/policy", 1, true);
    controller_commands_ = node_.subscribe<std_msgs::Float64MultiArray>(
        "/bad_input/command", 100,
        [this](const std_msgs::Float64MultiArray::ConstPtr& m) { commands_.push_back(m->data); });
    bad_controller_commands_ = node_.subscribe<std_msgs::Float64MultiArray>(
        "/bad_input/command_bad", 100,
        [this](const std_msgs::Float64MultiArray::ConstPtr& m) { bad_commands_.push_back(m->data); });
    ASSERT_TRUE(test::spinUntil(
        [&] {
          return command_.getNumSubscribers() > 0 && joint_states_.getNumSubscribers() >= 2 &&
                 controller_commands_.getNumPublishers() > 0 &&
                 logs_.subscriber().getNumPublishers() >= 2;
        },
        20.0));
  }

  std::vector<double> stepOnce() {
    Step call;
    call.request.steps = 1;
    EXPECT_TRUE(step_.call(call));
    return call.response.state.ctrl;
  }

  /// Publishes a good `command` to the paused simulator; returns the control of the first
  /// step (tried every 50 ms for up to 10 s) that applies `expected`, else of the last.
  std::vector<double> appliedControl(const std::vector<double>& command,
                                     const std::vector<double>& expected) {
    publishCommand(command);
    std::vector<double> ctrl;
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(10.0);
    do {
      test::spinFor(0.05);  // the paused simulator serves its callbacks every 50 ms
      ctrl = stepOnce();
    } while (ctrl != expected && ros::WallTime::now() < deadline);
    return ctrl;
  }

  /// Publishes a `command` the simulator must reject; returns the control of a step taken
  /// after the error naming `rejection` arrived on /rosout (so after it was handled).
  std::vector<double> controlAfterRejected(const std::vector<double>& command,
                                           const std::vector<std::string>& rejection) {
    publishCommand(command);
    EXPECT_TRUE(test::spinUntil([&] { return logs_.has("/simulator", Log::ERROR, rejection); },
                                10.0))
        << rejection.back();
    return stepOnce();
  }

  void publishCommand(const std::vector<double>& command) {
    std_msgs::Float64MultiArray msg;
    msg.data = command;
    command_.publish(msg);
  }

  sensor_msgs::JointState goodJointState() {
    sensor_msgs::JointState s;
    stamp_ += ros::Duration(1.0);  // well past the next control instant
    s.header.stamp = stamp_;
    s.name = {"pole_joint", "cart_joint"};
    s.position = {0.05, -0.2};
    s.velocity = {0.1, 0.3};
    return s;
  }

  /// Publishes a joint state; returns how many commands arrived in `out` within `wait`
  /// seconds (waiting stops at the first).
  std::size_t answers(const sensor_msgs::JointState& state, std::vector<std::vector<double>>* out,
                      double wait) {
    const std::size_t before = out->size();
    joint_states_.publish(state);
    ++joint_states_sent_;
    test::spinUntil([&] { return out->size() > before; }, wait);
    test::spinFor(0.05);  // a second, wrong, answer would arrive here
    return out->size() - before;
  }
  /// Expecting an answer: wait long. Expecting none: 0.3 s suffice on loopback.
  std::size_t answers(const sensor_msgs::JointState& state, std::vector<std::vector<double>>* out) {
    return answers(state, out, 5.0);
  }
  std::size_t noAnswer(const sensor_msgs::JointState& state, std::vector<std::vector<double>>* out) {
    return answers(state, out, 0.3);
  }

  /// One collector for the whole run.
  static test::LogCollector& logs() {
    static ros::NodeHandle node;
    static test::LogCollector collector(node);
    return collector;
  }

  ros::NodeHandle node_;
  test::LogCollector& logs_ = logs();
  ros::ServiceClient step_, get_state_, set_state_;
  ros::Publisher command_, joint_states_, policy_;
  ros::Subscriber controller_commands_, bad_controller_commands_;
  std::vector<std::vector<double>> commands_, bad_commands_;
  std::size_t joint_states_sent_ = 0;
  ros::Time stamp_{1000.0};
};

TEST_F(BadInputTest, SimulatorRejectsWrongSizeAndNanCommands) {
  using Control = std::vector<double>;
  // Commands are efforts: the cart motor's gear is 10 (urdf/cartpole.xml), so 5 N is 0.5.
  EXPECT_EQ(appliedControl({5.0}, {0.5}), Control{0.5});
  EXPECT_EQ(controlAfterRejected({0.1, 0.2}, {"command rejected", "2 efforts", "expected 1"}),
            Control{0.5})
      << "held the last good command";
  EXPECT_EQ(controlAfterRejected({kNaN}, {"command rejected", "cart_force", "not finite"}),
            Control{0.5})
      << "held the last good command";
  EXPECT_EQ(appliedControl({-2.5}, {-0.25}), Control{-0.25}) << "still serving";
  EXPECT_EQ(appliedControl({30.0}, {1.0}), Control{1.0}) << "clamped to the control range";
}

TEST_F(BadInputTest, SimulatorRejectsBadSimStates) {
  GetState get;
  ASSERT_TRUE(get_state_.call(get));
  const SimState good = get.response.state;
  struct Case {
    const char* field;
    SimState state;
  };
  std::vector<Case> cases;
  cases.push_back({"qpos", good});
  cases.back().state.qpos.push_back(0.0);  // wrong size
  cases.push_back({"qvel", good});
  cases.back().state.qvel.pop_back();  // wrong size
  cases.push_back({"qvel", good});
  cases.back().state.qvel[1] = kNaN;
  cases.push_back({"rng_state", good});
  cases.back().state.rng_state.resize(2);
  cases.push_back({"task", good});
  cases.back().state.task = "hopper";
  for (const Case& c : cases) {
    SetState set;
    set.request.state = c.state;
    ASSERT_TRUE(set_state_.call(set)) << c.field;
    EXPECT_FALSE(set.response.success) << c.field;
    EXPECT_NE(set.response.message.find(c.field), std::string::npos)
        << c.field << ": " << set.response.message;
    EXPECT_TRUE(test::spinUntil(
        [&] { return logs_.has("/simulator", Log::ERROR, {set.response.message}); }, 2.0))
        << set.response.message;
    std::printf("%s: %s\n", c.field, set.response.message.c_str());
    GetState after;
    ASSERT_TRUE(get_state_.call(after)) << "still serving";
    EXPECT_EQ(after.response.state.qpos, good.qpos) << "unchanged by a rejected state";
    EXPECT_EQ(after.response.state.qvel, good.qvel);
  }
  SetState set;
  set.request.state = good;
  ASSERT_TRUE(set_state_.call(set));
  EXPECT_TRUE(set.response.success) << set.response.message;
}

TEST_F(BadInputTest, ControllerRejectsBadJointStatesAndKeepsServing) {
  // Until its first good joint state the watchdog commands zero effort at 50 Hz.
  joint_states_.publish(goodJointState());
  ASSERT_TRUE(test::spinUntil([&] { return !commands_.empty() && commands_.back()[0] != 0.0; }, 5.0));
  test::spinFor(0.1);
  const std::size_t after_first = commands_.size();
  test::spinFor(0.3);
  ASSERT_EQ(commands_.size(), after_first) << "fresh joint state: the watchdog is quiet";

  struct Case {
    std::vector<std::string> expected;  ///< parts of the error
    sensor_msgs::JointState state;
  };
  std::vector<Case> cases;
  cases.push_back({{"unknown joint 'elbow'"}, goodJointState()});
  cases.back().state.name.push_back("elbow");
  cases.back().state.position.push_back(0.0);
  cases.back().state.velocity.push_back(0.0);
  cases.push_back({{"needs joint 'pole_joint'"}, goodJointState()});
  cases.back().state.name = {"cart_joint"};
  cases.back().state.position = {0.0};
  cases.back().state.velocity = {0.0};
  cases.push_back({{"2 joint names", "1 velocities"}, goodJointState()});
  cases.back().state.velocity.pop_back();
  cases.push_back({{"velocity of joint 'pole_joint'", "not finite"}, goodJointState()});
  cases.back().state.velocity[0] = kNaN;
  cases.push_back({{"position of joint 'cart_joint'", "not finite"}, goodJointState()});
  cases.back().state.position[1] = std::numeric_limits<double>::infinity();
  for (const Case& c : cases) {
    test::spinFor(kThrottle);
    EXPECT_EQ(noAnswer(c.state, &commands_), 0u) << c.expected[0];
    std::vector<std::string> parts = c.expected;
    parts.insert(parts.begin(), "joint state rejected");
    EXPECT_TRUE(test::spinUntil([&] { return logs_.has("/controller", Log::ERROR, parts); }, 2.0))
        << c.expected[0];
  }
  // Still serving: a good state is answered, in any joint order.
  sensor_msgs::JointState reordered = goodJointState();
  reordered.name = {"cart_joint", "pole_joint"};
  reordered.position = {-0.2, 0.05};
  reordered.velocity = {0.3, 0.1};
  ASSERT_EQ(answers(reordered, &commands_), 1u);
  ASSERT_EQ(answers(goodJointState(), &commands_), 1u);
  EXPECT_EQ(commands_[commands_.size() - 2], commands_.back());
}

TEST_F(BadInputTest, MalformedPolicyMessageRejected) {
  ASSERT_TRUE(test::spinUntil([&] { return bad_controller_commands_.getNumPublishers() > 0; }, 10.0));
  EXPECT_EQ(noAnswer(goodJointState(), &bad_commands_), 0u) << "no policy, no command";

  PolicyParams wrong = toMsg(test::balancingCartpolePolicy());
  wrong.theta.pop_back();
  wrong.version = 41;
  policy_.publish(wrong);
  EXPECT_TRUE(test::spinUntil(
      [&] { return logs_.has("/controller_bad", Log::ERROR, {"version 41 rejected", "theta"}); }, 5.0));
  EXPECT_EQ(noAnswer(goodJointState(), &bad_commands_), 0u);
  // The node repeats why it has no policy while joint states arrive (at most every 5 s).
  const std::vector<std::string> why = {"no policy to run", "policy message rejected", "theta"};
  for (int i = 0; i < 30 && !logs_.has("/controller_bad", Log::ERROR, why); ++i) {
    EXPECT_EQ(noAnswer(goodJointState(), &bad_commands_), 0u) << "no policy, no command";
  }
  EXPECT_TRUE(logs_.has("/controller_bad", Log::ERROR, why));

  PolicyParams nan = toMsg(test::balancingCartpolePolicy());
  nan.obs_mean[2] = kNaN;
  nan.version = 42;
  policy_.publish(nan);
  EXPECT_TRUE(test::spinUntil(
      [&] { return logs_.has("/controller_bad", Log::ERROR, {"version 42 rejected", "normalizer mean"}); }, 5.0));

  PolicyParams good = toMsg(test::balancingCartpolePolicy());
  good.version = 43;
  policy_.publish(good);
  ASSERT_TRUE(test::spinUntil(
      [&] { return logs_.has("/controller_bad", Log::INFO, {"running policy version 43"}); }, 5.0));
  ASSERT_EQ(answers(goodJointState(), &bad_commands_), 1u) << "serves the good policy";
  // /controller answers every state sent in this test, in order; under load its answers
  // to the earlier ones may still be arriving, so wait for all of them: the last is to
  // this one (>=: a late answer to the previous test's states may come first).
  ASSERT_TRUE(test::spinUntil([&] { return commands_.size() >= joint_states_sent_; }, 10.0))
      << commands_.size() << " answers from /controller to " << joint_states_sent_ << " states";
  EXPECT_EQ(bad_commands_.back(), commands_.back()) << "same policy, same state, same command";
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "bad_input_test"); }
