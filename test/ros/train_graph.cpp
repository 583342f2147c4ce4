// The training graph of train.launch on cart-pole (2 rollout nodes, learner by hand):
// /learner/update trains (the return improves, the policy version advances), after a
// rollout node is killed the next update still succeeds with the one left, and a
// worker started later joins in.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <trpo_ros/PolicyParams.h>
#include <trpo_ros/TrainingStats.h>
#include <trpo_ros/TrajectoryBatch.h>

#include "deploy_helpers.h"
#include "train_helpers.h"

namespace trpo_ros {
namespace {

// rollout_node of the same build (the test binary sits beside it), as /<name>.
pid_t startRolloutNode(const std::string& name, int worker_id) {
  char path[4096];
  const ssize_t n = ::readlink("/proc/self/exe", path, sizeof(path) - 1);
  const std::string self(path, static_cast<std::size_t>(std::max<ssize_t>(n, 0)));
  const std::string executable = self.substr(0, self.rfind('/')) + "/rollout_node";
  const std::string args[] = {"__name:=" + name, "_task:=cartpole",
                              std::string("_task_directory:=") + TRPO_SOURCE_DIR "/config/tasks",
                              "_worker_id:=" + std::to_string(worker_id), "_seed:=3"};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(executable.c_str(), executable.c_str(), args[0].c_str(), args[1].c_str(),
            args[2].c_str(), args[3].c_str(), args[4].c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

TEST(TrainGraph, UpdatesImproveTheReturnAndSurviveAWorkerKilled) {
  ros::NodeHandle node;
  ASSERT_TRUE(ros::service::waitForService("/learner/update", ros::Duration(30.0)));

  std::vector<PolicyParams> policies;
  ros::Subscriber policy_subscriber = node.subscribe<PolicyParams>(
      "/policy", 10, [&](const PolicyParams::ConstPtr& msg) { policies.push_back(*msg); });
  ASSERT_TRUE(test::spinUntil([&] { return !policies.empty(); }, 10.0));
  EXPECT_EQ(policies.back().version, 0U);
  EXPECT_EQ(policies.back().task, "cartpole");

  // Several calls of two iterations each.
  std::vector<TrainingStats> stats;
  for (int call = 0; call < 4; ++call) {
    Update update;
    ASSERT_TRUE(test::callUpdate(2, &update));
    ASSERT_TRUE(update.response.success) << update.response.message;
    ASSERT_EQ(update.response.stats.size(), 2U);
    for (const TrainingStats& s : update.response.stats) stats.push_back(s);
  }
  for (std::size_t i = 0; i < stats.size(); ++i) {
    EXPECT_EQ(stats[i].iteration, i + 1);
    EXPECT_EQ(stats[i].policy_version, i + 1);
    EXPECT_EQ(stats[i].env_steps, 4000U * (i + 1));  // batch_steps of config/cartpole.yaml
    EXPECT_GT(stats[i].episodes, 0U);
    EXPECT_TRUE(std::isfinite(stats[i].mean_return));
    EXPECT_LE(stats[i].kl, 0.01 * (1 + 1e-9));  // max_kl of the config
  }
  // A random linear policy balances for about 20 steps; 8 iterations of TRPO several
  // times longer (500 is the episode limit).
  EXPECT_GT(stats.back().mean_return, 3.0 * stats.front().mean_return)
      << "first " << stats.front().mean_return << ", last " << stats.back().mean_return;
  ASSERT_TRUE(test::spinUntil([&] { return policies.back().version == 8U; }, 5.0));

  // A worker dies without unregistering; the next update uses the other one.
  ASSERT_TRUE(test::killNode("/rollout_1"));
  for (int call = 0; call < 2; ++call) {
    Update update;
    ASSERT_TRUE(test::callUpdate(1, &update));
    ASSERT_TRUE(update.response.success) << update.response.message;
    ASSERT_EQ(update.response.stats.size(), 1U);
    EXPECT_EQ(update.response.stats[0].policy_version, 9U + call);
    EXPECT_EQ(update.response.stats[0].env_steps, 4000U * (9 + call));
  }
  ASSERT_TRUE(test::spinUntil([&] { return policies.back().version == 10U; }, 5.0));

  // A new worker joins between iterations and contributes to the next ones.
  std::set<std::string> senders;
  ros::Subscriber batches = node.subscribe<TrajectoryBatch>(
      "/trajectories", 10, [&](const TrajectoryBatch::ConstPtr& msg) {
        if (msg->policy_version >= 10U) senders.insert(msg->worker);
      });
  const pid_t joined = startRolloutNode("rollout_2", 2);
  ASSERT_GT(joined, 0);
  // Its subscription to the requests is the last thing it sets up.
  ASSERT_TRUE(test::spinUntil(
      [&] { return test::isSubscriber("/rollout_2", "/learner/sample_request"); }, 20.0));
  // The learner does not wait for a late worker, so a slow process start may miss the
  // first iterations after it joined: it must have contributed within ten.
  std::uint32_t version = 10;
  for (int call = 0; call < 10 && senders.count("/rollout_2") == 0; ++call) {
    Update update;
    ASSERT_TRUE(test::callUpdate(1, &update));
    ASSERT_TRUE(update.response.success) << update.response.message;
    EXPECT_EQ(update.response.stats.back().policy_version, ++version);
    // Its batch, if it sent one, may still be on its way to this test.
    test::spinUntil([&] { return senders.count("/rollout_2") > 0; }, 0.5);
  }
  EXPECT_EQ(senders.count("/rollout_2"), 1U);
  EXPECT_TRUE(test::spinUntil([&] { return senders.count("/rollout_0") > 0; }, 10.0));
  ::kill(joined, SIGINT);
  ::waitpid(joined, nullptr, 0);
  std::string output;  // the learner is idle now: its folder can go
  if (node.getParam("/learner/output", output)) std::filesystem::remove_all(output);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "train_graph_test"); }
