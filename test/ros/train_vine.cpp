// Vine mode through the graph: each iteration gathers the config's 800 Q-values (8
// trunks of 500 steps, K = 4 branches of 50 steps per state) from two workers, and
// training improves the return.
#include <cmath>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <trpo_ros/TrainingStats.h>

#include "deploy_helpers.h"
#include "train_helpers.h"

namespace trpo_ros {
namespace {

TEST(TrainVine, VineIterationsImproveTheReturn) {
  ros::NodeHandle node;
  ASSERT_TRUE(ros::service::waitForService("/learner/update", ros::Duration(30.0)));
  std::vector<TrainingStats> published;
  ros::Subscriber stats_subscriber = node.subscribe<TrainingStats>(
      "/learner/stats", 100, [&](const TrainingStats::ConstPtr& msg) { published.push_back(*msg); });
  ASSERT_TRUE(test::spinUntil([&] { return stats_subscriber.getNumPublishers() > 0; }, 10.0));

  Update update;
  ASSERT_TRUE(test::callUpdate(8, &update));
  ASSERT_TRUE(update.response.success) << update.response.message;
  const std::vector<TrainingStats>& stats = update.response.stats;
  ASSERT_EQ(stats.size(), 8U);
  std::uint64_t previous_steps = 0;
  for (std::size_t i = 0; i < stats.size(); ++i) {
    EXPECT_EQ(stats[i].policy_version, i + 1);
    // Trunk steps (8 x 500) plus branch steps (200 states x 4 branches, up to 50 each).
    const std::uint64_t steps = stats[i].env_steps - previous_steps;
    EXPECT_GT(steps, 4000U + 800U);
    EXPECT_LE(steps, 4000U * 2 + 800U * 50);  // at most two workers' rounding of the trunks
    previous_steps = stats[i].env_steps;
    EXPECT_TRUE(std::isnan(stats[i].value_loss));  // no value function in vine mode
  }
  EXPECT_GT(stats.back().mean_return, 3.0 * stats.front().mean_return)
      << "first " << stats.front().mean_return << ", last " << stats.back().mean_return;
  // ~stats carries the same numbers.
  // (Should this test's subscription have been slow to connect, it missed the first.)
  ASSERT_TRUE(test::spinUntil(
      [&] { return !published.empty() && published.back().iteration == 8U; }, 10.0));
  EXPECT_EQ(published.back().env_steps, stats.back().env_steps);
  EXPECT_EQ(published.back().mean_return, stats.back().mean_return);
  std::string output;  // the learner is idle now: its folder can go
  if (node.getParam("/learner/output", output)) std::filesystem::remove_all(output);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "train_vine_test"); }
