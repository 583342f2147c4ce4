// /learner without workers: an update fails after ~timeout (2 s here) with a message
// naming the cause, never hangs; ~save_policy is served while an update waits; a
// malformed batch and one with a value the task cannot produce are rejected, batches of
// another version or run are dropped, and the node keeps serving.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <future>
#include <string>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rosgraph_msgs/Log.h>
#include <trpo_ros/SampleRequest.h>
#include <trpo_ros/SavePolicy.h>
#include <trpo_ros/TrajectoryBatch.h>

#include "deploy_helpers.h"
#include "train_helpers.h"
#include "trpo_ros/core/policy_file.h"

namespace trpo_ros {
namespace {

/// Calls ~update in the background; returns once the learner asks for experience (then
/// in *request) or after 10 s. The update is left waiting for data.
std::future<Update> updateInBackground(ros::NodeHandle& node, SampleRequest* request) {
  ros::Subscriber requests = node.subscribe<SampleRequest>(
      "/learner/sample_request", 1,
      [request](const SampleRequest::ConstPtr& msg) { *request = *msg; });
  std::future<Update> pending = std::async(std::launch::async, [] {
    Update update;
    test::callUpdate(1, &update);
    return update;
  });
  test::spinUntil([&] { return !request->mode.empty(); }, 10.0);
  return pending;
}

std::string tempPath(const std::string& name) {
  return "/tmp/trpo_learner_timeout_" + std::to_string(::getpid()) + "_" + name;
}

TEST(LearnerTimeout, UpdateWithoutDataFailsWithAReason) {
  ASSERT_TRUE(ros::service::waitForService("/learner/update", ros::Duration(30.0)));
  for (int attempt = 0; attempt < 2; ++attempt) {  // and again: nothing stuck after a failure
    Update update;
    const auto start = std::chrono::steady_clock::now();
    ASSERT_TRUE(test::callUpdate(1, &update));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_FALSE(update.response.success);
    EXPECT_TRUE(update.response.stats.empty());
    const std::string& message = update.response.message;
    EXPECT_NE(message.find("no experience arrived for policy version 0 within 2 s (~timeout)"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("got 0 of 4000 environment steps"), std::string::npos) << message;
    EXPECT_NE(message.find("Start rollout nodes for task cartpole"), std::string::npos) << message;
    EXPECT_GE(seconds, 2.0);
    EXPECT_LT(seconds, 30.0);  // failed by the timeout, did not hang
  }
}

TEST(LearnerTimeout, SavePolicyIsServedWhileAnUpdateWaits) {
  ASSERT_TRUE(ros::service::waitForService("/learner/save_policy", ros::Duration(30.0)));
  ros::NodeHandle node;
  SampleRequest request;
  std::future<Update> pending = updateInBackground(node, &request);
  // The update is waiting once the learner asks for experience.
  ASSERT_TRUE(test::spinUntil([&] { return !request.mode.empty(); }, 10.0));
  SavePolicy save;
  save.request.path = tempPath("policy.trpo");
  ASSERT_TRUE(ros::service::call("/learner/save_policy", save));
  EXPECT_TRUE(save.response.success) << save.response.message;
  // The save came back while the update is still waiting for data.
  EXPECT_EQ(pending.wait_for(std::chrono::seconds(0)), std::future_status::timeout);
  const PolicyFileContents saved = loadPolicyFile(save.request.path);
  EXPECT_EQ(saved.task, "cartpole");
  EXPECT_EQ(saved.policy_version, 0U);
  EXPECT_EQ(saved.theta.size(), 6);  // the paper's linear cart-pole policy
  EXPECT_FALSE(pending.get().response.success);

  SavePolicy empty;
  ASSERT_TRUE(ros::service::call("/learner/save_policy", empty));
  EXPECT_FALSE(empty.response.success);
  EXPECT_EQ(empty.response.message, "path is empty");
  ::unlink(save.request.path.c_str());
}

TEST(LearnerTimeout, MalformedBatchIsRejected) {
  ros::NodeHandle node;
  // Four batches are published back to back: a queue of one would drop some.
  ros::Publisher trajectories = node.advertise<TrajectoryBatch>("/trajectories", 10);
  std::string rejection;
  ros::Subscriber log = node.subscribe<rosgraph_msgs::Log>(
      "/rosout", 100, [&](const rosgraph_msgs::Log::ConstPtr& msg) {
        if (msg->name == "/learner" && msg->msg.find("/impostor") != std::string::npos) {
          rejection = msg->msg;
        }
      });
  SampleRequest request;
  std::future<Update> pending = updateInBackground(node, &request);
  // Answer the learner's request with a batch whose arrays do not fit its sizes.
  ASSERT_TRUE(test::spinUntil([&] { return !request.mode.empty(); }, 10.0));
  ASSERT_TRUE(test::spinUntil([&] { return trajectories.getNumSubscribers() > 0; }, 10.0));
  TrajectoryBatch bad;
  bad.policy_version = request.policy_version;
  bad.request_id = request.request_id;
  bad.run_id = request.run_id;
  bad.worker = "/impostor";
  bad.task = "cartpole";
  bad.observation_size = 4;
  bad.action_size = 1;
  bad.distribution_size = 2;
  bad.num_steps = 4000;
  bad.observations.assign(10, 0.0);  // should be 16000
  trajectories.publish(bad);
  // And a well-formed batch of a policy version the learner is not gathering.
  TrajectoryBatch old;
  old.policy_version = request.policy_version + 5;
  old.request_id = request.request_id;
  old.worker = "/from_the_past";
  old.task = "cartpole";
  old.observation_size = 4;
  old.action_size = 1;
  old.distribution_size = 2;
  old.num_steps = 1;
  old.observations.assign(4, 0.0);
  old.actions.assign(1, 0.0);
  old.rewards.assign(1, 1.0);
  old.distributions.assign(2, 0.0);
  old.segment_ends.assign(1, 1);
  old.segment_terminal.assign(1, 0);
  old.final_observations.assign(4, 0.0);
  old.run_id = request.run_id;
  trajectories.publish(old);
  // A well-formed batch of this version and request from a stale worker of another run.
  TrajectoryBatch stale = old;
  stale.policy_version = request.policy_version;
  stale.worker = "/stale_worker";
  stale.run_id = "an-earlier-run";
  trajectories.publish(stale);
  // One of this run, but with a reward cart-pole cannot give (at most 1 per step).
  TrajectoryBatch absurd = stale;
  absurd.worker = "/absurd";
  absurd.run_id = request.run_id;
  absurd.rewards.assign(1, 1e300);
  trajectories.publish(absurd);
  ASSERT_TRUE(test::spinUntil([&] { return !rejection.empty(); }, 10.0));
  EXPECT_NE(rejection.find("rejected a batch of /impostor: TrajectoryBatch.observations: has 10 "
                           "values, expected 16000"),
            std::string::npos)
      << rejection;
  const Update update = pending.get();
  EXPECT_FALSE(update.response.success);
  EXPECT_NE(update.response.message.find("got 0 of 4000"), std::string::npos)
      << update.response.message;
  EXPECT_NE(update.response.message.find("dropped 2 batches of other runs, policy versions"),
            std::string::npos)
      << update.response.message;
  EXPECT_NE(update.response.message.find(
                "rejected 2 batches (last: /absurd: paths.rewards[0] = 1e+300 is beyond what the "
                "task can produce (|reward| per step <= 1))"),
            std::string::npos)
      << update.response.message;
  // Still serving.
  SavePolicy save;
  save.request.path = tempPath("after.trpo");
  ASSERT_TRUE(ros::service::call("/learner/save_policy", save));
  EXPECT_TRUE(save.response.success) << save.response.message;
  ::unlink(save.request.path.c_str());
  std::string output;  // nothing was trained: the learner's folder can go
  if (node.getParam("/learner/output", output)) std::filesystem::remove_all(output);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  return trpo_ros::test::testMain(argc, argv, "learner_timeout_test");
}
