// A rollout node answers the learner's requests (rollout_ros.h): a copy of a request
// (the learner sends one when it heard nothing: the batch may have been lost) gets the
// same batch again; a new policy message, even of the same version, gets a new batch
// sampled with it; the next request id a batch of its own.
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>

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

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  return trpo_ros::test::testMain(argc, argv, "rollout_requests_test");
}
