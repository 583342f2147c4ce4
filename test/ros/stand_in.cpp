// simulator_node as a delayed, noisy stand-in robot (stand_in.h), driven by policy_node
// through deploy.launch: the controller keeps the robot going (it commands every step and
// balances the pole far longer than no control does), and each published joint state is
// the true state of ~joint_state_delay earlier plus uniform noise of the set size, by
// stepping the paused simulator one step at a time and comparing with ~step's true state.
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/SetBool.h>

#include <trpo_ros/Step.h>

#include "deploy_helpers.h"
#include "trpo_ros/ros/stand_in.h"

namespace trpo_ros {
namespace {

constexpr double kDt = 0.02;  // cart-pole: frame skip 2 x 0.01 s

struct Recorded {
  std::vector<sensor_msgs::JointState> states;
  std::size_t commands = 0;
  std::vector<double> returns;
};

// The refusal simulator_node gives a stand-in parameter out of its domain, naming it.
std::string refusal(const StandInSettings& settings) {
  try {
    settings.check();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(StandIn, RefusesImpossibleRobotsNamingTheParameter) {
  StandInSettings settings;
  EXPECT_EQ(refusal(settings), "");
  settings.friction_scale = 100.0;
  settings.command_delay = 1.0;
  EXPECT_EQ(refusal(settings), "") << "each knob's maximum is allowed";
  settings = StandInSettings();
  settings.friction_scale = 1e308;  // finite, but no robot
  EXPECT_NE(refusal(settings).find("~friction_scale must be > 0 and at most 100"),
            std::string::npos)
      << refusal(settings);
  settings = StandInSettings();
  settings.mass_scale = 0.0;
  EXPECT_NE(refusal(settings).find("~mass_scale"), std::string::npos);
  settings = StandInSettings();
  settings.command_delay = 1e6;
  EXPECT_NE(refusal(settings).find("~command_delay must be >= 0 s and at most 1 s"),
            std::string::npos)
      << refusal(settings);
  settings = StandInSettings();
  settings.joint_state_delay = std::nan("");
  EXPECT_NE(refusal(settings).find("~joint_state_delay"), std::string::npos);
}

TEST(StandIn, DelayedNoisyStandInIsDrivenAndPublishesLateNoisyStates) {
  ros::NodeHandle node;
  ros::NodeHandle private_node("~");
  double delay = 0.0, position_noise = 0.0, velocity_noise = 0.0;
  ASSERT_TRUE(private_node.getParam("joint_state_delay", delay));
  ASSERT_TRUE(private_node.getParam("joint_position_noise", position_noise));
  ASSERT_TRUE(private_node.getParam("joint_velocity_noise", velocity_noise));
  const int lag = static_cast<int>(std::lround(delay / kDt));
  ASSERT_GE(lag, 1);

  Recorded got;
  auto states = node.subscribe<sensor_msgs::JointState>(
      "/joint_states", 1000,
      [&](const sensor_msgs::JointState::ConstPtr& msg) { got.states.push_back(*msg); });
  auto commands = node.subscribe<std_msgs::Float64MultiArray>(
      "/command", 1000, [&](const std_msgs::Float64MultiArray::ConstPtr&) { ++got.commands; });
  auto returns = node.subscribe<std_msgs::Float64>(
      "/simulator/episode_return", 100,
      [&](const std_msgs::Float64::ConstPtr& msg) { got.returns.push_back(msg->data); });

  // The robot keeps going: 1500 commands (lockstep: one per step), and the episodes last
  // far longer than the ~30 steps in which the pole falls without control.
  ASSERT_TRUE(test::spinUntil([&] { return got.commands >= 1500; }, 60.0))
      << "commands " << got.commands << ", states " << got.states.size();
  double steps_per_episode = 0.0;
  for (double r : got.returns) steps_per_episode += r;  // cart-pole: +1 per step
  steps_per_episode = got.returns.empty() ? 1500.0 : steps_per_episode / got.returns.size();
  // Twice the ~30 steps in which the pole falls without control.
  EXPECT_GT(steps_per_episode, 60.0) << got.returns.size() << " episodes ended";

  // Stepped by hand, each published state against the true states ~step returns.
  ros::ServiceClient pause = node.serviceClient<std_srvs::SetBool>("/simulator/pause");
  ros::ServiceClient step = node.serviceClient<Step>("/simulator/step");
  std_srvs::SetBool pause_call;
  pause_call.request.data = true;
  ASSERT_TRUE(pause.call(pause_call));
  test::spinFor(0.5);  // the last states of the running simulator arrive
  std::vector<SimState> truth;
  std::vector<sensor_msgs::JointState> published;
  for (int i = 0; i < 120; ++i) {
    const std::size_t before = got.states.size();
    Step call;
    call.request.steps = 1;
    ASSERT_TRUE(step.call(call));
    ASSERT_TRUE(test::spinUntil([&] { return got.states.size() > before; }, 5.0));
    truth.push_back(call.response.state);
    published.push_back(got.states.back());
  }
  // Residuals at each lag, over the steps whose state `lag` steps back is in the same
  // episode (a reset restarts the sensors).
  auto residuals = [&](int k, std::vector<double>* positions, std::vector<double>* velocities) {
    for (std::size_t i = static_cast<std::size_t>(k) + 1; i < truth.size(); ++i) {
      const SimState& then = truth[i - static_cast<std::size_t>(k)];
      if (truth[i].episode_step != then.episode_step + static_cast<std::uint32_t>(k)) continue;
      for (std::size_t j = 0; j < 2; ++j) {
        positions->push_back(published[i].position[j] - then.qpos[j]);
        velocities->push_back(published[i].velocity[j] - then.qvel[j]);
      }
    }
  };
  std::vector<double> positions, velocities;
  residuals(lag, &positions, &velocities);
  ASSERT_GT(positions.size(), 100u);
  double velocity_square = 0.0;
  for (std::size_t n = 0; n < positions.size(); ++n) {
    EXPECT_LE(std::fabs(positions[n]), position_noise + 1e-12) << n;
    EXPECT_LE(std::fabs(velocities[n]), velocity_noise + 1e-12) << n;
    velocity_square += velocities[n] * velocities[n];
  }
  // Measurably noisy: U(-a, a) has rms a / sqrt(3).
  const double rms = std::sqrt(velocity_square / velocities.size());
  EXPECT_NEAR(rms, velocity_noise / std::sqrt(3.0), 0.25 * velocity_noise) << rms;
  // Delayed by the set amount: at any other lag the states do not fit within the noise.
  for (int k = 0; k <= lag + 2; ++k) {
    if (k == lag) continue;
    std::vector<double> p, v;
    residuals(k, &p, &v);
    double worst = 0.0;
    for (double r : p) worst = std::max(worst, std::fabs(r));
    EXPECT_GT(worst, position_noise) << "the states fit lag " << k << " as well as " << lag;
  }
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "stand_in_test"); }
