// Position-target deploy (a task in position mode, test/ros/data/pd_arm.yaml): policy_node,
// given only the policy file, commands joint-position targets q* = default + scale x
// clamp(action) in rad, in joint order, the layout naming the joints (ros_control's
// JointGroupPositionController contract); the simulator takes those targets and its PD
// torques for them are kp (q* - q) - kd q'. position_targets_unlimited.test runs the same on
// test/models/unlimited_arm.yaml, whose motors have no control range: the torques are
// not clamped.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <std_msgs/Float64MultiArray.h>
#include <trpo_ros/Step.h>

#include "deploy_helpers.h"
#include "trpo_ros/ros/sim_state_conversions.h"
#include "trpo_ros/sim/environment.h"

namespace trpo_ros {
namespace {

const std::string kTask = std::string(TRPO_SOURCE_DIR) + "/test/ros/data/pd_arm.yaml";
const std::string kUnlimitedTask = std::string(TRPO_SOURCE_DIR) + "/test/models/unlimited_arm.yaml";

Environment makeArm(const std::string& task_file) {
  EnvironmentSettings settings;
  settings.task_file = task_file;
  return Environment(settings);
}

/// A freshly initialised policy (4 -> 8 tanh -> 2, seed 5, output scale 0.9 so that some
/// actions leave [-1, 1] and are clamped) with the recipe the learner writes; its task
/// definition names a model that does not exist (the node must not need it).
PolicyFileContents armPolicy(const std::string& task_file) {
  PolicyArchitecture a;
  a.hidden_sizes = {8};
  a.output_scale = 0.9;
  a.observation_clip = 5.0;
  PolicyFileContents c = test::freshTaskPolicy(task_file, a, /*seed=*/5, /*policy_version=*/0);
  c.recipe.task_definition = test::withAbsentModel(c.recipe.task_definition);
  return c;
}

TEST(PositionTargets, CommandIsTheTargetAndTheSimulatorsPdTracksIt) {
  ros::NodeHandle node;
  std::string policy_file;
  ASSERT_TRUE(node.getParam("/position_targets_test/policy", policy_file));
  const PolicyFileContents contents = loadPolicyFile(policy_file);
  StochasticPolicy policy = makePolicy(contents);
  const bool unlimited = node.param("/position_targets_test/unlimited", false);
  Environment environment = makeArm(unlimited ? kUnlimitedTask : kTask);
  double largest_control = 0.0;
  const Task& task = environment.task();

  std::vector<std::vector<double>> commands;
  std::vector<std::string> labels;
  std::size_t defaults = 0;  // the watchdog's action 0 (the default pose) before any state
  auto subscriber = node.subscribe<std_msgs::Float64MultiArray>(
      "/command", 100, [&](const std_msgs::Float64MultiArray::ConstPtr& msg) {
        if (msg->data == std::vector<double>{0.3, -0.4}) {
          ++defaults;
          return;
        }
        commands.push_back(msg->data);
        labels.push_back(msg->layout.dim.empty() ? "" : msg->layout.dim[0].label);
      });
  ASSERT_TRUE(ros::service::waitForService("/simulator/step", ros::Duration(30.0)));
  ros::ServiceClient step = node.serviceClient<Step>("/simulator/step");
  ASSERT_TRUE(test::spinUntilConnected({}, {subscriber}, 30.0));
  test::spinFor(1.0);  // the controller's connection to /joint_states

  std::vector<SimSnapshot> states;
  int clamped = 0;
  for (int k = 0; k < 15; ++k) {
    const std::size_t before = commands.size();
    Step call;
    call.request.steps = 1;
    ASSERT_TRUE(step.call(call)) << "step " << k;
    states.push_back(fromMsg(call.response.state));
    ASSERT_TRUE(test::spinUntil([&] { return commands.size() > before; }, 10.0))
        << "no command answered the state of step " << k;
    test::spinFor(0.08);  // past the next control instant (period 0.01 s)
    const std::vector<double>& command = commands.back();
    EXPECT_EQ(labels.back(), "shoulder,elbow");

    // The command: q* = default + scale x clamp(mean action, -1, 1) at the observation.
    environment.restore(states.back());
    Eigen::VectorXd action(2);
    policy.meanAction(environment.observation(), action);
    ASSERT_EQ(command.size(), 2u);
    for (int a = 0; a < 2; ++a) {
      const PdGains& g = task.pd[static_cast<std::size_t>(a)];
      clamped += std::abs(action[a]) > 1.0;
      const double target = g.default_position + g.scale * std::min(1.0, std::max(-1.0, action[a]));
      EXPECT_NEAR(command[a], target, 1e-12) << "step " << k << " joint " << a;
    }
    if (k == 0) continue;
    // The step after a command applied the PD law to it from the state before the step
    // (frame_skip 1): torque = gear x ctrl = kp (q* - q) - kd q'.
    const std::vector<double>& target = commands[commands.size() - 2];
    const SimSnapshot& from = states[states.size() - 2];
    const SimSnapshot& to = states.back();
    if (to.episode_step != from.episode_step + 1) continue;  // an episode ended between
    for (int a = 0; a < 2; ++a) {
      const PdGains& g = task.pd[static_cast<std::size_t>(a)];
      const double torque = g.stiffness * (target[a] - from.qpos[a]) - g.damping * from.qvel[a];
      EXPECT_NEAR(2.0 * to.ctrl[a], torque, 1e-9) << "step " << k << " joint " << a;
      largest_control = std::max(largest_control, std::abs(to.ctrl[a]));
    }
  }
  // Unlimited motors: tau / gear beyond any [-1, 1], applied as it is.
  if (unlimited) EXPECT_GT(largest_control, 1.0);
  // Both kinds of action entry were checked: within [-1, 1], and clamped to it.
  EXPECT_GT(clamped, 0);
  EXPECT_LT(clamped, 30);
  std::printf("position targets: %zu commands checked, %d clamped action entries, %zu default-pose "
              "(watchdog) commands\n", commands.size(), clamped, defaults);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  return trpo_ros::test::testMain(argc, argv, "position_targets_test",
                                  {{"--write-policy", [] { return trpo_ros::armPolicy(trpo_ros::kTask); }},
                                   {"--write-unlimited-policy",
                                    [] { return trpo_ros::armPolicy(trpo_ros::kUnlimitedTask); }}});
}
