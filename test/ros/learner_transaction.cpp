// Regression (issue 11): one batch of the right shape and the current version whose
// values were finite but absurd (1e300) made the update throw out of the ~update
// service after the trainer's version had advanced with no policy published, and every
// later update failed: training was wedged for good. Now an iteration is all or nothing:
// the rogue batch (published on /trajectories like any node of the master may) fails
// the update with a message naming its sender, the learner's version, /policy,
// checkpoint.bin, policy.trpo and progress.csv stay exactly as they were, and the next
// update with healthy workers succeeds. The same holds when the outputs cannot be
// written (policy.trpo or checkpoint.bin replaced by a folder: the rename fails as on a
// full or broken disk).
#include <sys/stat.h>

#include <filesystem>
#include <future>
#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <trpo_ros/PolicyParams.h>
#include <trpo_ros/SampleRequest.h>
#include <trpo_ros/TrajectoryBatch.h>

#include "deploy_helpers.h"
#include "train_helpers.h"

namespace trpo_ros {
namespace {

namespace fs = std::filesystem;

class LearnerTransactionTest : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(ros::service::waitForService("/learner/update", ros::Duration(60.0)));
    ASSERT_TRUE(node_.getParam("/learner/output", output_));
    gate_ = node_.advertise<SampleRequest>("/gate/sample_request", 1, true);
    trajectories_ = node_.advertise<TrajectoryBatch>("/trajectories", 4);
    requests_ = node_.subscribe<SampleRequest>(
        "/learner/sample_request", 10, [this](const SampleRequest::ConstPtr& msg) {
          std::lock_guard<std::mutex> lock(mutex_);
          request_ = *msg;
          if (forward_) gate_.publish(*msg);
        });
    policies_ = node_.subscribe<PolicyParams>("/policy", 10, [this](const PolicyParams::ConstPtr& msg) {
      std::lock_guard<std::mutex> lock(mutex_);
      policy_versions_.push_back(msg->version);
    });
    ASSERT_TRUE(test::spinUntil(
        [&] {
          return gate_.getNumSubscribers() >= 2 && trajectories_.getNumSubscribers() >= 1 &&
                 !policy_versions_.empty();
        },
        60.0));
  }

  /// Runs one ~update; healthy workers answer when `forward`, else `during` runs once
  /// the learner asks for experience.
  Update update(bool forward, const std::function<void(const SampleRequest&)>& during = {}) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      forward_ = forward;
      request_ = SampleRequest();
    }
    std::future<Update> pending = std::async(std::launch::async, [] {
      Update call;
      EXPECT_TRUE(test::callUpdate(1, &call));
      return call;
    });
    if (during) {
      EXPECT_TRUE(test::spinUntil([&] { return !request_.mode.empty(); }, 20.0));
      during(request_);
    }
    while (pending.wait_for(std::chrono::milliseconds(10)) != std::future_status::ready) {
      ros::spinOnce();
    }
    return pending.get();
  }

  struct Outputs {
    std::string checkpoint, policy, progress;
  };
  Outputs outputs() const {
    const fs::path folder(output_);
    return {test::fileBytes(folder / "checkpoint.bin"), test::fileBytes(folder / "policy.trpo"),
            test::fileBytes(folder / "progress.csv")};
  }
  void expectUnchanged(const Outputs& before, std::size_t policies_before) {
    const Outputs after = outputs();
    EXPECT_EQ(after.checkpoint, before.checkpoint) << "checkpoint.bin changed";
    EXPECT_EQ(after.policy, before.policy) << "policy.trpo changed";
    EXPECT_EQ(after.progress, before.progress) << "progress.csv changed";
    test::spinFor(0.5);
    EXPECT_EQ(policy_versions_.size(), policies_before) << "a policy was published";
    for (const auto& entry : fs::directory_iterator(output_)) {
      EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos)
          << "temporary file left: " << entry.path();
    }
  }

  TrajectoryBatch rogueBatch(const SampleRequest& request) const {
    TrajectoryBatch bad;
    bad.policy_version = request.policy_version;
    bad.request_id = request.request_id;
    bad.run_id = request.run_id;  // any node of the master can read it: not authentication
    bad.worker = "/rogue";
    bad.task = "cartpole";
    bad.observation_size = 4;
    bad.action_size = 1;
    bad.distribution_size = 2;
    bad.num_steps = 4000;  // the whole batch
    bad.simulator_steps = 4000;
    bad.observations.assign(4 * 4000, 1e300);
    bad.actions.assign(4000, 1e300);
    bad.rewards.assign(4000, 1e300);
    bad.distributions.assign(2 * 4000, 0.0);
    bad.segment_ends = {4000};
    bad.segment_terminal = {0};
    bad.final_observations.assign(4, 1e300);
    return bad;
  }

  ros::NodeHandle node_;
  std::string output_;
  ros::Publisher gate_, trajectories_;
  ros::Subscriber requests_, policies_;
  std::mutex mutex_;
  bool forward_ = false;
  SampleRequest request_;
  std::vector<std::uint32_t> policy_versions_;
};

TEST_F(LearnerTransactionTest, NothingWedgesTraining) {
  Update first = update(true);
  ASSERT_TRUE(first.response.success) << first.response.message;
  ASSERT_EQ(first.response.stats.back().policy_version, 1u);
  ASSERT_TRUE(test::spinUntil([&] { return policy_versions_.back() == 1u; }, 10.0));

  // A rogue batch of 1e300 values for the current version and request.
  Outputs before = outputs();
  std::size_t policies = policy_versions_.size();
  const Update rogue = update(false, [&](const SampleRequest& request) {
    EXPECT_EQ(request.policy_version, 1u);
    trajectories_.publish(rogueBatch(request));
  });
  EXPECT_FALSE(rogue.response.success);
  EXPECT_TRUE(rogue.response.stats.empty());
  EXPECT_NE(rogue.response.message.find("/rogue"), std::string::npos) << rogue.response.message;
  expectUnchanged(before, policies);

  // Healthy workers: the next iteration is the second one, from policy version 1.
  Update healthy = update(true);
  ASSERT_TRUE(healthy.response.success) << healthy.response.message;
  EXPECT_EQ(healthy.response.stats.back().iteration, 2u);
  EXPECT_EQ(healthy.response.stats.back().policy_version, 2u);
  ASSERT_TRUE(test::spinUntil([&] { return policy_versions_.back() == 2u; }, 10.0));

  // The policy file cannot be replaced (a folder in its place): nothing changes.
  const fs::path folder(output_);
  before = outputs();
  policies = policy_versions_.size();
  fs::rename(folder / "policy.trpo", folder / "policy.saved");
  fs::create_directories(folder / "policy.trpo" / "blocker");
  const Update no_policy = update(true);
  EXPECT_FALSE(no_policy.response.success);
  EXPECT_NE(no_policy.response.message.find("policy.trpo"), std::string::npos)
      << no_policy.response.message;
  EXPECT_NE(no_policy.response.message.find("nothing changed"), std::string::npos)
      << no_policy.response.message;
  fs::remove_all(folder / "policy.trpo");
  fs::rename(folder / "policy.saved", folder / "policy.trpo");
  expectUnchanged(before, policies);

  // The checkpoint cannot be replaced: the policy file, already renamed, is put back.
  fs::rename(folder / "checkpoint.bin", folder / "checkpoint.saved");
  fs::create_directories(folder / "checkpoint.bin" / "blocker");
  const Update no_checkpoint = update(true);
  EXPECT_FALSE(no_checkpoint.response.success);
  EXPECT_NE(no_checkpoint.response.message.find("checkpoint.bin"), std::string::npos)
      << no_checkpoint.response.message;
  fs::remove_all(folder / "checkpoint.bin");
  fs::rename(folder / "checkpoint.saved", folder / "checkpoint.bin");
  expectUnchanged(before, policies);

  // And training goes on from there.
  healthy = update(true);
  ASSERT_TRUE(healthy.response.success) << healthy.response.message;
  EXPECT_EQ(healthy.response.stats.back().iteration, 3u);
  EXPECT_EQ(healthy.response.stats.back().policy_version, 3u);
  ASSERT_TRUE(test::spinUntil([&] { return policy_versions_.back() == 3u; }, 10.0));
  fs::remove_all(folder);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  return trpo_ros::test::testMain(argc, argv, "learner_transaction_test");
}
