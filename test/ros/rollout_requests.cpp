// A rollout node answers the learner's requests (rollout_ros.h): a copy of a request
// (the learner sends one when it heard nothing: the batch may have been lost) gets the
// same batch again; a new policy message, even of the same version, gets a new batch
// sampled with it; the next request id a batch of its own.
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include <trpo_ros/PolicyParams.h>
#include <trpo_ros/SampleRequest.h>
#include <trpo_ros/TrajectoryBatch.h>

#include "deploy_helpers.h"
#include "trpo_ros/ros/policy_conversions.h"

namespace trpo_ros {
namespace {

SampleRequest singlePath(std::uint32_t version, std::uint32_t id) {
  SampleRequest request;
  request.policy_version = version;
  request.request_id = id;
  request.mode = "single_path";
  request.steps = 300;
  return request;
}

bool sameSamples(const TrajectoryBatch& a, const TrajectoryBatch& b) {
  return a.observations == b.observations && a.actions == b.actions && a.rewards == b.rewards &&
         a.distributions == b.distributions && a.segment_ends == b.segment_ends;
}

TEST(RolloutRequests, ACopyGetsTheSameBatchAndANewPolicyANewOne) {
  ros::NodeHandle node;
  std::vector<TrajectoryBatch> batches;
  ros::Subscriber trajectories = node.subscribe<TrajectoryBatch>(
      "/trajectories", 100, [&](const TrajectoryBatch::ConstPtr& msg) { batches.push_back(*msg); });
  ros::Publisher policies = node.advertise<PolicyParams>("/policy", 1, true);
  ros::Publisher requests = node.advertise<SampleRequest>("/learner/sample_request", 1, true);
  const PolicyFileContents policy = test::balancingCartpolePolicy();  // version 7
  policies.publish(toMsg(policy));
  ASSERT_TRUE(test::spinUntil(
      [&] { return policies.getNumSubscribers() > 0 && requests.getNumSubscribers() > 0; }, 20.0));

  // Request 1 until it is answered (until this test's subscription is connected, the
  // batches are lost: what the learner's copies are for).
  ASSERT_TRUE(test::spinUntil(
      [&] {
        requests.publish(singlePath(7, 1));
        return test::spinUntil([&] { return !batches.empty(); }, 1.0);
      },
      20.0));
  const TrajectoryBatch first = batches.front();
  EXPECT_EQ(first.policy_version, 7U);
  EXPECT_EQ(first.request_id, 1U);
  EXPECT_EQ(first.worker, "/rollout_0");
  EXPECT_EQ(first.num_steps, 300U);

  // A copy: the same batch again.
  std::size_t seen = batches.size();
  requests.publish(singlePath(7, 1));
  ASSERT_TRUE(test::spinUntil([&] { return batches.size() > seen; }, 10.0));
  for (std::size_t i = seen; i < batches.size(); ++i) {
    EXPECT_EQ(batches[i].request_id, 1U);
    EXPECT_TRUE(sameSamples(batches[i], first)) << "answer " << i;
  }

  // Another policy under the same version (a restarted learner): the request it re-arms
  // is answered with a batch of that policy (the actions' distributions differ).
  PolicyFileContents other = policy;
  other.theta.head(4) *= -0.5;
  policies.publish(toMsg(other));
  ASSERT_TRUE(test::spinUntil(
      [&] { return !batches.empty() && batches.back().distributions != first.distributions; },
      10.0));
  EXPECT_EQ(batches.back().request_id, 1U);
  EXPECT_EQ(batches.back().num_steps, 300U);
  EXPECT_FALSE(sameSamples(batches.back(), first));

  // The next request: a batch of its own (another seed: another first episode).
  requests.publish(singlePath(7, 2));
  ASSERT_TRUE(test::spinUntil(
      [&] { return !batches.empty() && batches.back().request_id == 2U; }, 10.0));
  EXPECT_NE(batches.back().observations, first.observations);
  for (const TrajectoryBatch& batch : batches) EXPECT_EQ(batch.policy_version, 7U);
}

TEST(RolloutRequests, ARequestTooLargeIsRefusedByNameAndTheNextIsAnswered) {
  ros::NodeHandle node;
  std::vector<TrajectoryBatch> batches;
  std::vector<std::string> errors;  // the rollout node's ERROR lines on /rosout
  ros::Subscriber trajectories = node.subscribe<TrajectoryBatch>(
      "/trajectories", 100, [&](const TrajectoryBatch::ConstPtr& msg) { batches.push_back(*msg); });
  ros::Subscriber log = node.subscribe<rosgraph_msgs::Log>(
      "/rosout", 100, [&](const rosgraph_msgs::Log::ConstPtr& msg) {
        if (msg->level == rosgraph_msgs::Log::ERROR && msg->name == "/rollout_0") {
          errors.push_back(msg->msg);
        }
      });
  ros::Publisher policies = node.advertise<PolicyParams>("/policy", 1, true);
  ros::Publisher requests = node.advertise<SampleRequest>("/learner/sample_request", 1, true);
  PolicyFileContents policy = test::balancingCartpolePolicy();
  policy.policy_version = 8;  // not the version the other test's answers were cached under
  policies.publish(toMsg(policy));
  ASSERT_TRUE(test::spinUntil(
      [&] {
        return policies.getNumSubscribers() > 0 && requests.getNumSubscribers() > 0 &&
               trajectories.getNumPublishers() > 0 && log.getNumPublishers() >= 2;
      },
      20.0));

  // 50M single-path steps: cart-pole would sample for a minute and hold gigabytes.
  SampleRequest huge = singlePath(8, 1);
  huge.steps = 50000000;
  requests.publish(huge);
  ASSERT_TRUE(test::spinUntil([&] { return !errors.empty(); }, 10.0));
  EXPECT_NE(errors.back().find("single_path request of 50000000 steps exceeds ~max_rollout_steps "
                               "10000000"),
            std::string::npos)
      << errors.back();

  // A vine request whose trunks and branches add up past the bound.
  SampleRequest vine;
  vine.policy_version = 8;
  vine.request_id = 2;
  vine.mode = "vine";
  vine.vine_trunks = 16;
  vine.vine_trunk_length = 1000;
  vine.vine_q_values = 4000000;
  vine.vine_actions_per_state = 4;
  vine.vine_rollout_length = 50;
  vine.vine_gamma = 0.99;
  requests.publish(vine);
  ASSERT_TRUE(test::spinUntil([&] { return errors.size() >= 2; }, 10.0));
  EXPECT_NE(errors.back().find("vine request of 200016000 steps"), std::string::npos)
      << errors.back();

  // The node is free at once for the next request.
  requests.publish(singlePath(8, 3));
  ASSERT_TRUE(test::spinUntil([&] { return !batches.empty(); }, 10.0));
  for (const TrajectoryBatch& batch : batches) {
    EXPECT_EQ(batch.policy_version, 8U);
    EXPECT_EQ(batch.request_id, 3U);
    EXPECT_EQ(batch.num_steps, 300U);
  }
}

// At start-up a worker's first batch is often ready before the learner has connected to
// /trajectories; published then, it would be lost until the learner asked again seconds
// later. The worker holds it until someone listens (up to 2 s).
TEST(RolloutRequests, ABatchReadyBeforeAnyoneListensWaitsForTheSubscriber) {
  ros::NodeHandle node;
  ros::Publisher policies = node.advertise<PolicyParams>("/policy", 1, true);
  ros::Publisher requests = node.advertise<SampleRequest>("/learner/sample_request", 1, true);
  PolicyFileContents policy = test::balancingCartpolePolicy();
  policy.policy_version = 9;
  policies.publish(toMsg(policy));
  requests.publish(singlePath(9, 1));
  ASSERT_TRUE(test::spinUntil(
      [&] { return policies.getNumSubscribers() > 0 && requests.getNumSubscribers() > 0; }, 20.0));
  // 300 cart-pole steps take milliseconds: the batch is sampled while nobody listens
  // (the earlier tests' subscriptions are gone with them).
  ros::WallDuration(0.5).sleep();

  std::vector<TrajectoryBatch> batches;
  ros::Subscriber trajectories = node.subscribe<TrajectoryBatch>(
      "/trajectories", 100, [&](const TrajectoryBatch::ConstPtr& msg) { batches.push_back(*msg); });
  // No request is sent again: the one batch must come as it is.
  ASSERT_TRUE(test::spinUntil([&] { return !batches.empty(); }, 1.4));
  EXPECT_EQ(batches.front().policy_version, 9U);
  EXPECT_EQ(batches.front().request_id, 1U);
  EXPECT_EQ(batches.front().num_steps, 300U);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  return trpo_ros::test::testMain(argc, argv, "rollout_requests_test");
}
