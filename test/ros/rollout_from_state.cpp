// ~rollout_from_state of a rollout node: K actions of the current policy at a saved
// state and their Q estimates with common random numbers; the same request gives the
// same answer, and it is exactly VineSampler::rolloutFromState with the config's gamma.
// Bad requests are rejected with a reason and the node keeps serving.
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include "trpo_ros/ros/sim_state_conversions.h"
#include <trpo_ros/RolloutFromState.h>

#include "deploy_helpers.h"
#include "trpo_ros/ros/policy_conversions.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/samplers.h"

namespace trpo_ros {
namespace {

const char kService[] = "/rollout_0/rollout_from_state";

// A cart-pole policy that balances badly (zero mean force, std 1 in control units), so
// branches fall at different times and their Q differ.
PolicyFileContents weakPolicy() {
  PolicyFileContents c = test::balancingCartpolePolicy();
  c.theta.setZero();
  c.policy_version = 3;
  return c;
}

Environment makeEnvironment(const std::string& task) {
  EnvironmentSettings settings;
  settings.task = task;
  settings.seed = 9;
  return Environment(settings);
}

// A state a few steps into an episode.
SimSnapshot someState() {
  Environment environment = makeEnvironment("cartpole");
  environment.reset();
  for (int i = 0; i < 5; ++i) environment.step(Eigen::VectorXd::Constant(1, 0.3));
  return environment.snapshot();
}

RolloutFromState request(int k, int horizon, std::uint64_t seed) {
  RolloutFromState call;
  call.request.state = toMsg(someState());
  call.request.k = static_cast<std::uint32_t>(k);
  call.request.horizon = static_cast<std::uint32_t>(horizon);
  call.request.seed = seed;
  return call;
}

TEST(RolloutFromState, KActionsAndQWithCommonRandomNumbers) {
  ros::NodeHandle node;
  ASSERT_TRUE(ros::service::waitForService(kService, ros::Duration(30.0)));

  RolloutFromState early = request(4, 100, 11);
  ASSERT_TRUE(ros::service::call(kService, early));
  EXPECT_FALSE(early.response.success);
  EXPECT_NE(early.response.message.find("no policy received"), std::string::npos)
      << early.response.message;

  const PolicyFileContents policy = weakPolicy();
  ros::Publisher publisher = node.advertise<PolicyParams>("/policy", 1, true);
  publisher.publish(toMsg(policy));
  RolloutFromState first = request(4, 100, 11);
  ASSERT_TRUE(test::spinUntil(
      [&] { return ros::service::call(kService, first) && first.response.success; }, 10.0))
      << first.response.message;
  EXPECT_NE(first.response.message.find("policy version 3"), std::string::npos);
  ASSERT_EQ(first.response.action_size, 1U);
  ASSERT_EQ(first.response.actions.size(), 4U);
  ASSERT_EQ(first.response.q.size(), 4U);
  for (double q : first.response.q) {
    EXPECT_TRUE(std::isfinite(q));
    EXPECT_GT(q, 0.0);      // +1 per step survived
    EXPECT_LT(q, 100.0);    // at most sum of 0.99^t over 100 steps
  }
  EXPECT_NE(first.response.q[0], first.response.q[1]);  // the actions matter

  // The same request: bit-identical answer.
  RolloutFromState again = request(4, 100, 11);
  ASSERT_TRUE(ros::service::call(kService, again));
  ASSERT_TRUE(again.response.success);
  EXPECT_EQ(again.response.actions, first.response.actions);
  EXPECT_EQ(again.response.q, first.response.q);

  // Another seed: other actions.
  RolloutFromState other = request(4, 100, 12);
  ASSERT_TRUE(ros::service::call(kService, other));
  ASSERT_TRUE(other.response.success);
  EXPECT_NE(other.response.actions, first.response.actions);

  // Exactly the sampler's computation, with the config's gamma (0.99).
  Environment environment = makeEnvironment("cartpole");
  VineSettings settings;
  settings.gamma = 0.99;
  VineSampler sampler(&environment, settings);
  StochasticPolicy local = makePolicy(policy);
  Eigen::MatrixXd actions;
  Eigen::VectorXd q;
  sampler.rolloutFromState(someState(), 4, 100, 11, &local, &actions, &q);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(first.response.actions[k], actions(0, k));
    EXPECT_EQ(first.response.q[k], q(k));
  }
}

TEST(RolloutFromState, BadRequestsAreRejectedAndTheNodeKeepsServing) {
  ASSERT_TRUE(ros::service::waitForService(kService, ros::Duration(30.0)));
  RolloutFromState zero = request(0, 10, 1);
  ASSERT_TRUE(ros::service::call(kService, zero));
  EXPECT_FALSE(zero.response.success);
  EXPECT_NE(zero.response.message.find("k and horizon must be >= 1"), std::string::npos)
      << zero.response.message;

  RolloutFromState huge = request(100000, 100000, 1);
  ASSERT_TRUE(ros::service::call(kService, huge));
  EXPECT_FALSE(huge.response.success);
  EXPECT_NE(huge.response.message.find("exceeds ~max_rollout_steps"), std::string::npos)
      << huge.response.message;

  RolloutFromState hopper = request(2, 10, 1);
  Environment other = makeEnvironment("hopper");
  other.reset();
  hopper.request.state = toMsg(other.snapshot());
  ASSERT_TRUE(ros::service::call(kService, hopper));
  EXPECT_FALSE(hopper.response.success);
  EXPECT_NE(hopper.response.message.find("hopper"), std::string::npos) << hopper.response.message;

  RolloutFromState nan = request(2, 10, 1);
  nan.request.state.qvel[0] = std::nan("");
  ASSERT_TRUE(ros::service::call(kService, nan));
  EXPECT_FALSE(nan.response.success);
  EXPECT_NE(nan.response.message.find("qvel"), std::string::npos) << nan.response.message;

  RolloutFromState good = request(2, 10, 1);
  ASSERT_TRUE(ros::service::call(kService, good));
  EXPECT_TRUE(good.response.success) << good.response.message;
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  return trpo_ros::test::testMain(argc, argv, "rollout_from_state_test");
}
