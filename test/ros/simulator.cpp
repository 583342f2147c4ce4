// simulator_node: the state round trip (the future after ~set_state equals the one
// recorded), ~step only while paused, ~reset, /clock.
#include <vector>

#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>

#include "trpo_ros/ros/sim_state_conversions.h"
#include <trpo_ros/GetState.h>
#include <trpo_ros/SetState.h>
#include <trpo_ros/Step.h>

#include "deploy_helpers.h"

namespace trpo_ros {
namespace {

// urdf/hopper.xml: every motor has gear 200, so an effort of 200 N m is a control of 1.
constexpr double kHopperGear = 200.0;

/// The controls (MuJoCo ctrl) that commanded efforts (N m) become.
std::vector<double> controlsOf(const std::vector<double>& efforts) {
  std::vector<double> controls;
  for (const double effort : efforts) controls.push_back(effort / kHopperGear);
  return controls;
}

class SimulatorTest : public testing::Test {
 protected:
  void SetUp() override {
    for (const char* name : {"/simulator/step", "/simulator/get_state", "/simulator/set_state",
                             "/simulator/pause", "/simulator/reset"}) {
      ASSERT_TRUE(ros::service::waitForService(name, ros::Duration(20.0))) << name;
    }
    // Persistent: hundreds of calls over one connection each, not a master lookup and a
    // new connection per call (one of those failed under load in a clean-clone run).
    step_ = node_.serviceClient<Step>("/simulator/step", true);
    get_state_ = node_.serviceClient<GetState>("/simulator/get_state", true);
    set_state_ = node_.serviceClient<SetState>("/simulator/set_state", true);
    pause_ = node_.serviceClient<std_srvs::SetBool>("/simulator/pause", true);
    reset_ = node_.serviceClient<std_srvs::Trigger>("/simulator/reset", true);
    command_ = node_.advertise<std_msgs::Float64MultiArray>("/command", 1, true);
    ASSERT_TRUE(test::spinUntil([&] { return command_.getNumSubscribers() > 0; }, 20.0));
  }

  /// Publishes a (non-zero) command and waits until the paused simulator holds it,
  /// leaving its state as it was. A step is the only sign that a command was taken, so:
  /// from a fresh episode (whose first step never ends it, which would zero the command)
  /// step once, look at the control used, put the state back, until it is the command.
  testing::AssertionResult command(const std::vector<double>& efforts) {
    GetState saved, fresh;
    std_srvs::Trigger reset;
    if (!get_state_.call(saved) || !reset_.call(reset) || !get_state_.call(fresh)) {
      return testing::AssertionFailure() << "get_state or reset failed";
    }
    std_msgs::Float64MultiArray msg;
    msg.data = efforts;
    command_.publish(msg);
    const auto restore = [&](const SimState& state) {
      SetState set;
      set.request.state = state;
      return set_state_.call(set) && set.response.success;
    };
    const bool taken = test::spinUntil(
        [&] {
          const bool used = stepOnce().ctrl == controlsOf(efforts);
          return restore(fresh.response.state) && used;
        },
        20.0);
    if (!taken) return testing::AssertionFailure() << "the simulator did not take the command";
    if (!restore(saved.response.state)) return testing::AssertionFailure() << "set_state failed";
    return testing::AssertionSuccess();
  }

  SimState stepOnce() {
    Step call;
    call.request.steps = 1;
    EXPECT_TRUE(step_.call(call));
    return call.response.state;
  }

  void setPaused(bool paused) {
    std_srvs::SetBool call;
    call.request.data = paused;
    ASSERT_TRUE(pause_.call(call));
    ASSERT_TRUE(call.response.success);
  }

  ros::NodeHandle node_;
  ros::ServiceClient step_, get_state_, set_state_, pause_, reset_;
  ros::Publisher command_;
};

void expectIdentical(const SimState& a, const SimState& b, int step) {
  // Bit-identical: exact comparison of every field.
  EXPECT_EQ(a.time, b.time) << "step " << step;
  EXPECT_EQ(a.qpos, b.qpos) << "step " << step;
  EXPECT_EQ(a.qvel, b.qvel) << "step " << step;
  EXPECT_EQ(a.act, b.act) << "step " << step;
  EXPECT_EQ(a.ctrl, b.ctrl) << "step " << step;
  EXPECT_EQ(a.qacc_warmstart, b.qacc_warmstart) << "step " << step;
  EXPECT_EQ(a.rng_state, b.rng_state) << "step " << step;
  EXPECT_EQ(a.episode_step, b.episode_step) << "step " << step;
}

TEST_F(SimulatorTest, FutureAfterSetStateEqualsRecorded) {
  const std::vector<double> efforts = {80.0, -60.0, 160.0};  // N m
  ASSERT_TRUE(command(efforts));
  const SimState start = stepOnce();
  ASSERT_EQ(start.ctrl, (std::vector<double>{0.4, -0.3, 0.8}));
  ASSERT_EQ(start.qpos.size(), 6u);
  // 120 steps: the hopper falls under constant torques and auto_reset starts a new
  // episode from the restored reset-noise generator.
  std::vector<SimState> recorded;
  for (int i = 0; i < 120; ++i) recorded.push_back(stepOnce());
  EXPECT_LT(recorded.back().episode_step, 120u) << "expected a reset within the recording";

  // Elsewhere in between: other commands, a reset.
  ASSERT_TRUE(command({-200.0, 200.0, -200.0}));
  for (int i = 0; i < 30; ++i) stepOnce();
  std_srvs::Trigger reset;
  ASSERT_TRUE(reset_.call(reset));
  ASSERT_TRUE(command(efforts));

  SetState set;
  set.request.state = start;
  ASSERT_TRUE(set_state_.call(set));
  ASSERT_TRUE(set.response.success) << set.response.message;
  GetState get;
  ASSERT_TRUE(get_state_.call(get));
  expectIdentical(get.response.state, start, 0);
  for (int i = 0; i < 120; ++i) expectIdentical(stepOnce(), recorded[i], i + 1);
}

TEST_F(SimulatorTest, StepOnlyWhilePausedAndClockInSimulatedTime) {
  std::vector<double> clocks;
  std::vector<sensor_msgs::JointState> states;
  auto clock = node_.subscribe<rosgraph_msgs::Clock>(
      "/clock", 100, [&](const rosgraph_msgs::Clock::ConstPtr& m) { clocks.push_back(m->clock.toSec()); });
  auto joints = node_.subscribe<sensor_msgs::JointState>(
      "/joint_states", 100, [&](const sensor_msgs::JointState::ConstPtr& m) { states.push_back(*m); });
  // Connected both ways once a step's joint state and clock have come (the messages of
  // steps before may be lost); from then on every message arrives, in order.
  Step probe;
  probe.request.steps = 1;
  ASSERT_TRUE(test::spinUntil(
      [&] {
        return step_.call(probe) &&
               test::spinUntil([&] { return !states.empty() && !clocks.empty(); }, 0.5);
      },
      20.0));

  Step call;
  call.request.steps = 5;
  ASSERT_TRUE(step_.call(call));
  // The last of the five states is the one the call returned; the five are the last
  // five received (and each step published one clock message first).
  const auto last_arrived = [&] {
    return !states.empty() && states.back().position == call.response.state.qpos &&
           !clocks.empty() && clocks.back() == states.back().header.stamp.toSec();
  };
  ASSERT_TRUE(test::spinUntil(last_arrived, 10.0));
  ASSERT_GE(states.size(), 5u);
  ASSERT_GE(clocks.size(), 5u);
  for (std::size_t i = 1; i < 5; ++i) {
    const std::size_t c = clocks.size() - 5 + i, s = states.size() - 5 + i;
    EXPECT_NEAR(clocks[c] - clocks[c - 1], 0.008, 1e-9);  // hopper dt
    EXPECT_NEAR(states[s].header.stamp.toSec(), clocks[c], 1e-9);
  }
  const std::vector<std::string> expected_joints = {"rootx", "rootz", "rooty",
                                                    "thigh_joint", "leg_joint", "foot_joint"};
  EXPECT_EQ(states.back().name, expected_joints);
  EXPECT_EQ(states.back().position, call.response.state.qpos);
  EXPECT_EQ(states.back().velocity, call.response.state.qvel);

  // Running: ~step refuses (the call fails), and the simulation advances by itself in
  // simulated time without jumping back across the auto resets.
  setPaused(false);
  EXPECT_FALSE(step_.call(call));
  ASSERT_TRUE(test::spinUntil([&] { return clocks.size() >= 400; }, 20.0));
  setPaused(true);
  for (std::size_t i = 1; i < clocks.size(); ++i) ASSERT_GT(clocks[i], clocks[i - 1]);
  EXPECT_TRUE(step_.call(call));
}

TEST_F(SimulatorTest, ResetStartsANewEpisodeWithZeroCommand) {
  ASSERT_TRUE(command({100.0, 100.0, 100.0}));
  for (int i = 0; i < 3; ++i) stepOnce();
  std_srvs::Trigger reset;
  ASSERT_TRUE(reset_.call(reset));
  EXPECT_TRUE(reset.response.success);
  GetState get;
  ASSERT_TRUE(get_state_.call(get));
  EXPECT_EQ(get.response.state.episode_step, 0u);
  EXPECT_EQ(get.response.state.time, 0.0);
  const SimState after = stepOnce();
  EXPECT_EQ(after.ctrl, std::vector<double>(3, 0.0));
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "simulator_test"); }
