// policy_node builds the observation's last_action and history entries as the simulator
// does (ObservationHistory, from the joint states it answers and the commands it sends):
// driving an in-process Environment of test/ros/data/hopper_memory.yaml with the node's
// commands, every command equals, bit for bit, the policy's mean action at the
// Environment's own observation (a random network: any difference in the observation
// changes it), through an episode and a state offered again (same stamp).
#include <cstdio>
#include <string>
#include <vector>

#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>

#include "deploy_helpers.h"
#include "trpo_ros/sim/environment.h"

namespace trpo_ros {
namespace {

const std::string kTaskFile = std::string(TRPO_SOURCE_DIR) + "/test/ros/data/hopper_memory.yaml";

Environment makeHopper() {
  EnvironmentSettings settings;
  settings.task_file = kTaskFile;
  settings.seed = 4;
  return Environment(settings);
}

/// A random 29 -> 16 tanh -> 3 policy with a non-trivial normaliser, as the learner writes
/// it (self-contained: task definition and recipe).
PolicyFileContents memoryPolicy() {
  PolicyArchitecture a;
  a.hidden_sizes = {16};
  a.initial_log_std = -1.0;
  a.output_scale = 1.0;
  a.observation_clip = 5.0;
  PolicyFileContents c = test::freshTaskPolicy(kTaskFile, a, /*seed=*/3, /*policy_version=*/1);
  test::spreadNormalizer(-0.2, 0.3, 0.1, 1.0, &c);
  return c;
}

sensor_msgs::JointState jointState(const Environment& environment, const ros::Time& stamp) {
  sensor_msgs::JointState s;
  s.header.stamp = stamp;
  s.name = environment.jointNames();
  s.position.assign(environment.jointPositions().data(),
                    environment.jointPositions().data() + environment.jointPositions().size());
  s.velocity.assign(environment.jointVelocities().data(),
                    environment.jointVelocities().data() + environment.jointVelocities().size());
  return s;
}

TEST(MemoryDeploy, CommandsAreThePolicyAtTheSimulatorsObservationBitForBit) {
  ros::NodeHandle node;
  std::string policy_file;
  ASSERT_TRUE(ros::NodeHandle("~").getParam("policy", policy_file));
  const PolicyFileContents contents = loadPolicyFile(policy_file);
  StochasticPolicy policy = makePolicy(contents);
  Environment environment = makeHopper();
  ASSERT_TRUE(environment.task().hasObservationMemory());

  std::vector<std::vector<double>> commands;
  auto states = node.advertise<sensor_msgs::JointState>("/joint_states", 100);
  auto command_subscriber = node.subscribe<std_msgs::Float64MultiArray>(
      "/command", 100, [&](const std_msgs::Float64MultiArray::ConstPtr& msg) {
        if (msg->data != std::vector<double>(msg->data.size(), 0.0)) commands.push_back(msg->data);
      });
  ASSERT_TRUE(test::spinUntilConnected({states}, {command_subscriber}, 30.0));
  test::spinFor(0.5);

  const ros::Time start = ros::Time::now();
  Eigen::VectorXd action(3);
  int compared = 0;
  for (int k = 0; k < 60; ++k) {
    // One state per control instant (dt = 0.008 s), so none is decimated.
    const sensor_msgs::JointState state = jointState(environment, start + ros::Duration(0.008 * k));
    const int repeats = k == 20 ? 2 : 1;  // step 20 offered twice, at the same stamp
    std::vector<double> first;
    for (int r = 0; r < repeats; ++r) {
      const std::size_t before = commands.size();
      states.publish(state);
      ASSERT_TRUE(test::spinUntil([&] { return commands.size() > before; }, 10.0)) << "step " << k;
      policy.meanAction(environment.observation(), action);
      const Eigen::VectorXd expected = action.cwiseMax(-1.0).cwiseMin(1.0);
      ASSERT_EQ(commands.back().size(), 3u);
      for (int a = 0; a < 3; ++a) {
        ASSERT_EQ(commands.back()[static_cast<std::size_t>(a)], expected[a])
            << "step " << k << (r ? " (offered again)" : "") << ", actuator " << a;
      }
      ++compared;
    }
    // Past a termination the simulation goes on (the robot lying down): still a state.
    const std::vector<double>& command = commands.back();
    environment.stepControl(Eigen::Map<const Eigen::VectorXd>(command.data(), 3));
  }
  EXPECT_EQ(compared, 61);
  std::printf("hopper_memory: %d commands equal the policy at the simulator's observation, bit for bit\n",
              compared);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  return trpo_ros::test::testMain(argc, argv, "memory_deploy_test",
                                  {{"--write-memory-policy", trpo_ros::memoryPolicy}});
}
