// deploy.launch drives the simulator: a cart-pole policy deployed as /controller
// answers every joint state at the control rate with the policy's mean action, the
// simulator applies it, and the pole stays up for the whole episode.
#include <algorithm>
#include <cstdio>
#include <vector>

#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/SetBool.h>

#include "trpo_ros/ros/sim_state_conversions.h"
#include <trpo_ros/GetState.h>

#include "deploy_helpers.h"

namespace trpo_ros {
namespace {

struct Received {
  std::vector<sensor_msgs::JointState> states;
  std::vector<std::vector<double>> commands;
  std::vector<double> command_sim_times;  ///< ros::Time::now() (simulated) at receipt
  std::vector<double> command_wall_times;
  std::vector<double> returns;
};

TEST(Deploy, PolicyDrivesSimulatorAtControlRate) {
  ros::NodeHandle node;
  std::string policy_file;
  ASSERT_TRUE(ros::NodeHandle("~").getParam("policy", policy_file));
  bool use_sim_time = false;
  ASSERT_TRUE(node.getParam("/use_sim_time", use_sim_time));
  ASSERT_TRUE(use_sim_time) << "deploy.launch runs in simulated time";
  const PolicyFileContents contents = loadPolicyFile(policy_file);
  StochasticPolicy policy = makePolicy(contents);
  const Task task = makeTask(contents.task);

  Received got;
  auto states = node.subscribe<sensor_msgs::JointState>(
      "/joint_states", 1000,
      [&](const sensor_msgs::JointState::ConstPtr& msg) { got.states.push_back(*msg); });
  auto commands = node.subscribe<std_msgs::Float64MultiArray>(
      "/command", 1000, [&](const std_msgs::Float64MultiArray::ConstPtr& msg) {
        got.commands.push_back(msg->data);
        got.command_sim_times.push_back(ros::Time::now().toSec());
        got.command_wall_times.push_back(ros::WallTime::now().toSec());
      });
  auto returns = node.subscribe<std_msgs::Float64>(
      "/simulator/episode_return", 10,
      [&](const std_msgs::Float64::ConstPtr& msg) { got.returns.push_back(msg->data); });

  // Lockstep from the first step: the policy balances through the 500-step limit in every
  // episode (return 500); zero effort drops the pole after about 30 steps.
  ASSERT_TRUE(test::spinUntil([&] { return got.returns.size() >= 2; }, 60.0))
      << "no two episodes ended; states " << got.states.size() << ", commands "
      << got.commands.size();
  EXPECT_DOUBLE_EQ(got.returns[0], 500.0);
  EXPECT_DOUBLE_EQ(got.returns[1], 500.0);
  // Pause mid-episode (a reset zeroes the simulator's command).
  const std::size_t seen = got.commands.size();
  ASSERT_TRUE(test::spinUntil([&] { return got.commands.size() >= seen + 50; }, 20.0));

  ros::ServiceClient pause = node.serviceClient<std_srvs::SetBool>("/simulator/pause");
  ros::ServiceClient get_state = node.serviceClient<GetState>("/simulator/get_state");
  std_srvs::SetBool pause_call;
  pause_call.request.data = true;
  ASSERT_TRUE(pause.call(pause_call));
  GetState state_call;
  ASSERT_TRUE(get_state.call(state_call));
  ASSERT_EQ(state_call.response.state.ctrl.size(), 1u);
  // The simulator applied one of the controller's last commands (those around the pause;
  // the watchdog's zeros follow). It may still be on its way to this test.
  const double ctrl = state_call.response.state.ctrl[0];
  const std::size_t at_pause = got.commands.size();
  const auto applied = [&] {
    for (std::size_t i = at_pause >= 3 ? at_pause - 3 : 0; i < got.commands.size(); ++i) {
      if (got.commands[i][0] / test::kCartGear == ctrl && ctrl != 0.0) return true;
    }
    return false;
  };
  EXPECT_TRUE(test::spinUntil(applied, 10.0)) << "simulator ctrl " << ctrl;
  // States and commands come on separate connections: the last state before the pause can
  // reach this test after the command that answers it. Paused, the simulator publishes no
  // more states: wait until none has come for 0.3 s.
  for (std::size_t states_seen = 0; states_seen != got.states.size();) {
    states_seen = got.states.size();
    test::spinFor(0.3);
  }

  // Every command is the mean action of the policy at one of the joint states (or the
  // watchdog's zero effort before the first state arrived).
  std::vector<std::vector<double>> expected;
  Eigen::VectorXd observation, action(1);
  for (const sensor_msgs::JointState& s : got.states) {
    const auto n = static_cast<Eigen::Index>(s.name.size());
    task.observationFromJoints(s.name, Eigen::Map<const Eigen::VectorXd>(s.position.data(), n),
                               Eigen::Map<const Eigen::VectorXd>(s.velocity.data(), n),
                               &observation);
    policy.meanAction(observation, action);
    expected.push_back({test::kCartGear * std::min(1.0, std::max(-1.0, action(0)))});
  }
  // This test's subscriptions connect while the nodes already run: the first commands may
  // answer states it never saw, and the initial state re-offered before the controller
  // connected has no answer. From the first command that answers a state seen here on,
  // every command answers one of the next few states (or is the watchdog's zero).
  const auto answered = [&](const std::vector<double>& command, std::size_t from,
                            std::size_t to) -> std::size_t {
    for (std::size_t j = from; j < std::min(to, expected.size()); ++j) {
      if (command == expected[j]) return j;
    }
    return expected.size();
  };
  std::size_t start = 0, next = expected.size();
  for (; start < got.commands.size() && next == expected.size(); ++start) {
    ASSERT_EQ(got.commands[start].size(), 1u);
    next = answered(got.commands[start], 0, expected.size());
  }
  ASSERT_LT(next, expected.size()) << "no command answers a joint state seen by the test";
  const std::size_t first_answered_state = next++;
  std::size_t matched = 1, zeros = 0;
  for (std::size_t i = start; i < got.commands.size(); ++i) {
    const std::vector<double>& command = got.commands[i];
    ASSERT_EQ(command.size(), 1u);
    const std::size_t j = answered(command, next, next + 5);
    if (j < expected.size()) {
      ++matched;
      next = j + 1;
    } else if (command[0] == 0.0) {
      ++zeros;
    } else {
      ADD_FAILURE() << "command " << i << " (" << command[0]
                    << ") is not the policy's action at a recent state";
    }
  }
  EXPECT_GE(matched + 5, got.commands.size() - start + 1) << "zeros " << zeros;
  // Lockstep: one command per joint state from the first answered one on.
  EXPECT_NEAR(static_cast<double>(matched),
              static_cast<double>(got.states.size() - first_answered_state), 5.0);

  // Control rate: 1/dt = 50 Hz of simulated time.
  ASSERT_GE(got.commands.size(), 500u);
  const std::size_t first = 10, last = got.commands.size() - 1;
  const double sim_rate =
      (last - first) / (got.command_sim_times[last] - got.command_sim_times[first]);
  const double wall_rate =
      (last - first) / (got.command_wall_times[last] - got.command_wall_times[first]);
  std::printf("commands: %zu, %.2f Hz in simulated time, %.1f Hz wall (realtime_factor 4)\n",
              got.commands.size(), sim_rate, wall_rate);
  EXPECT_NEAR(sim_rate, 50.0, 2.5);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "deploy_test"); }
