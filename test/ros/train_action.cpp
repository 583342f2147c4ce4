// /learner/train (trpo_ros/Train action): feedback per iteration, result with the last
// stats and the output files; cancel between iterations leaves a valid policy.trpo and
// checkpoint.bin (both load, and agree with the result).
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include <actionlib/client/simple_action_client.h>
#include <actionlib_msgs/GoalID.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <trpo_ros/TrainAction.h>

#include "train_helpers.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/core/trainer.h"

namespace trpo_ros {
namespace {

using Client = actionlib::SimpleActionClient<TrainAction>;
using actionlib::SimpleClientGoalState;

/// Feedback of one goal, filled from the client's thread.
struct Feedbacks {
  std::mutex mutex;
  std::vector<TrainFeedback> items;
  std::size_t size() {
    std::lock_guard<std::mutex> lock(mutex);
    return items.size();
  }
};

void send(Client* client, std::uint32_t iterations, Feedbacks* feedbacks) {
  TrainGoal goal;
  goal.iterations = iterations;
  client->sendGoal(goal, Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
                   [feedbacks](const TrainFeedbackConstPtr& feedback) {
                     std::lock_guard<std::mutex> lock(feedbacks->mutex);
                     feedbacks->items.push_back(*feedback);
                   });
}

bool waitFor(const std::function<bool()>& done, double seconds) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(seconds);
  while (!done() && ros::ok() && ros::WallTime::now() < deadline) ros::WallDuration(0.01).sleep();
  return done();
}

/// The files a stopped goal left: the policy loads and has the result's version; the
/// checkpoint loads into a trainer of the learner's layout and holds the same iteration,
/// version and parameters.
void expectValidOutputs(const TrainResult& result) {
  ASSERT_FALSE(result.policy_path.empty());
  ASSERT_FALSE(result.checkpoint_path.empty());
  EXPECT_EQ(std::filesystem::path(result.policy_path).filename(), "policy.trpo");
  EXPECT_EQ(std::filesystem::path(result.checkpoint_path).filename(), "checkpoint.bin");
  PolicyFileContents policy;
  ASSERT_NO_THROW(policy = loadPolicyFile(result.policy_path));
  EXPECT_EQ(policy.policy_version, result.stats.policy_version);
  EXPECT_EQ(policy.task, "cartpole");

  TrainerSettings settings;
  std::vector<int> value_hidden;
  if (ros::param::get("/learner/value_function/hidden_sizes", value_hidden)) {
    settings.value_function.hidden_sizes = value_hidden;
  }
  Trainer trainer(policy.architecture, settings, 0);
  ASSERT_NO_THROW(trainer.loadCheckpoint(result.checkpoint_path));
  EXPECT_EQ(trainer.iteration(), result.stats.iteration);
  EXPECT_EQ(trainer.policyVersion(), result.stats.policy_version);
  EXPECT_EQ(trainer.policy().theta(), policy.theta);
}

class TrainActionTest : public testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(client_.waitForServer(ros::Duration(60.0))); }
  Client client_{"/learner/train", true};
};

TEST_F(TrainActionTest, GoalGivesFeedbackPerIterationAndAResult) {
  Feedbacks feedbacks;
  send(&client_, 3, &feedbacks);
  ASSERT_TRUE(client_.waitForResult(ros::Duration(240.0)));
  EXPECT_EQ(client_.getState(), SimpleClientGoalState::SUCCEEDED) << client_.getState().getText();
  const TrainResult result = *client_.getResult();
  EXPECT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.iterations_done, 3U);
  // Feedback may trail the result by a moment (separate topics).
  waitFor([&] { return feedbacks.size() >= 3; }, 5.0);
  std::lock_guard<std::mutex> lock(feedbacks.mutex);
  ASSERT_EQ(feedbacks.items.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(feedbacks.items[i].iterations_done, i + 1);
    EXPECT_EQ(feedbacks.items[i].stats.iteration, feedbacks.items[0].stats.iteration + i);
    EXPECT_GT(feedbacks.items[i].stats.env_steps, 0U);
  }
  EXPECT_EQ(result.stats.iteration, feedbacks.items.back().stats.iteration);
  EXPECT_EQ(result.stats.policy_version, feedbacks.items.back().stats.policy_version);
  EXPECT_EQ(result.stats.env_steps, feedbacks.items.back().stats.env_steps);
  expectValidOutputs(result);
}

TEST_F(TrainActionTest, ZeroIterationsIsRejected) {
  TrainGoal goal;
  goal.iterations = 0;
  client_.sendGoal(goal);
  ASSERT_TRUE(client_.waitForResult(ros::Duration(30.0)));
  EXPECT_EQ(client_.getState(), SimpleClientGoalState::ABORTED);
  EXPECT_NE(client_.getResult()->message.find("iterations must be >= 1"), std::string::npos)
      << client_.getResult()->message;
}

TEST_F(TrainActionTest, CancelGoalStopsBetweenIterations) {
  Feedbacks feedbacks;
  send(&client_, 100, &feedbacks);
  ASSERT_TRUE(waitFor([&] { return feedbacks.size() >= 1; }, 120.0));
  client_.cancelGoal();
  ASSERT_TRUE(client_.waitForResult(ros::Duration(120.0)));
  EXPECT_EQ(client_.getState(), SimpleClientGoalState::PREEMPTED) << client_.getState().getText();
  const TrainResult result = *client_.getResult();
  EXPECT_FALSE(result.success);
  EXPECT_GE(result.iterations_done, 1U);
  EXPECT_LT(result.iterations_done, 100U);
  EXPECT_NE(result.message.find("cancelled after"), std::string::npos) << result.message;
  waitFor([&] { return feedbacks.size() >= result.iterations_done; }, 5.0);
  {
    std::lock_guard<std::mutex> lock(feedbacks.mutex);
    ASSERT_EQ(feedbacks.items.size(), result.iterations_done);
    EXPECT_EQ(result.stats.iteration, feedbacks.items.back().stats.iteration);
  }
  expectValidOutputs(result);
}

TEST_F(TrainActionTest, CancelTopicStopsBetweenIterations) {
  ros::NodeHandle node;
  // What `rostopic pub /learner/train/cancel actionlib_msgs/GoalID "{}"` sends: an empty
  // id and stamp cancel every goal.
  ros::Publisher cancel = node.advertise<actionlib_msgs::GoalID>("/learner/train/cancel", 1);
  ASSERT_TRUE(waitFor([&] { return cancel.getNumSubscribers() > 0; }, 30.0));
  Feedbacks feedbacks;
  send(&client_, 100, &feedbacks);
  ASSERT_TRUE(waitFor([&] { return feedbacks.size() >= 1; }, 120.0));
  cancel.publish(actionlib_msgs::GoalID());
  ASSERT_TRUE(client_.waitForResult(ros::Duration(120.0)));
  EXPECT_EQ(client_.getState(), SimpleClientGoalState::PREEMPTED) << client_.getState().getText();
  const TrainResult result = *client_.getResult();
  EXPECT_GE(result.iterations_done, 1U);
  EXPECT_LT(result.iterations_done, 100U);
  expectValidOutputs(result);

  // The ~update service still trains from where the action stopped.
  Update update;
  ASSERT_TRUE(test::callUpdate(1, &update));
  ASSERT_TRUE(update.response.success) << update.response.message;
  EXPECT_EQ(update.response.stats.back().iteration, result.stats.iteration + 1);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "train_action_test");
  ros::AsyncSpinner spinner(1);  // the action client's callbacks
  spinner.start();
  return RUN_ALL_TESTS();
}
