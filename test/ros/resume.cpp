// A learner killed with SIGKILL mid-training and started again on the same output
// folder resumes at the last completed iteration with a bit-identical policy; the
// checkpoint is never left half-written (every restart loads it); progress.csv ends
// with each iteration exactly once.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <trpo_ros/PolicyParams.h>
#include <trpo_ros/TrainingStats.h>

#include "deploy_helpers.h"
#include "trpo_ros/core/policy_file.h"

namespace trpo_ros {
namespace {

// learner_node of the same build: the test binary sits beside it.
std::string learnerExecutable() {
  char path[4096];
  const ssize_t n = ::readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (n <= 0) return "learner_node";
  std::string self(path, static_cast<std::size_t>(n));
  return self.substr(0, self.rfind('/')) + "/learner_node";
}

pid_t startLearner() {
  const std::string executable = learnerExecutable();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(executable.c_str(), executable.c_str(), "__name:=learner", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// Iteration numbers of progress.csv's rows (its first column).
std::vector<int> progressIterations(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<int> iterations;
  std::getline(in, line);  // header
  while (std::getline(in, line)) iterations.push_back(std::stoi(line.substr(0, line.find(','))));
  return iterations;
}

std::vector<int> range(int first, int last) {
  std::vector<int> values;
  for (int i = first; i <= last; ++i) values.push_back(i);
  return values;
}

bool samePolicy(const PolicyParams& a, const PolicyParams& b) {
  return a.version == b.version && a.theta == b.theta && a.obs_mean == b.obs_mean &&
         a.obs_std == b.obs_std && a.obs_count == b.obs_count;
}

TEST(Resume, KilledLearnerResumesBitIdentical) {
  ros::NodeHandle node;
  std::string output;
  ASSERT_TRUE(node.getParam("/learner/output", output));
  const std::string progress = output + "/progress.csv";

  int instance = 0;
  std::map<int, std::vector<PolicyParams>> policies;  // per learner instance, in order
  std::vector<TrainingStats> stats;                   // of the current instance
  ros::Subscriber policy_subscriber = node.subscribe<PolicyParams>(
      "/policy", 10, [&](const PolicyParams::ConstPtr& msg) { policies[instance].push_back(*msg); });
  ros::Subscriber stats_subscriber = node.subscribe<TrainingStats>(
      "/learner/stats", 100, [&](const TrainingStats::ConstPtr& msg) { stats.push_back(*msg); });

  pid_t learner = startLearner();
  ASSERT_GT(learner, 0);
  const std::vector<double> kill_delays = {0.0, 0.12, 0.25};  // s after an iteration's stats
  for (std::size_t kill = 0; kill < kill_delays.size(); ++kill) {
    // Let this instance complete at least two iterations, then kill it at a moment that
    // varies from run to run (gathering, updating or writing).
    const std::size_t seen_before = stats.size();
    ASSERT_TRUE(test::spinUntil([&] { return stats.size() >= seen_before + 2; }, 60.0))
        << "instance " << instance << " does not train";
    test::spinFor(kill_delays[kill]);
    ASSERT_EQ(::kill(learner, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(learner, &status, 0), learner);
    test::spinFor(0.3);  // take in what the killed instance sent
    const std::uint32_t completed = stats.back().iteration;
    const std::vector<PolicyParams> before = policies[instance];

    // Start again on the same folder; it must publish the checkpoint's policy.
    ++instance;
    stats.clear();
    learner = startLearner();
    ASSERT_GT(learner, 0);
    ASSERT_TRUE(test::spinUntil([&] { return !policies[instance].empty(); }, 30.0))
        << "the restarted learner published no policy (checkpoint unreadable?)";
    const PolicyParams resumed = policies[instance].front();
    // Every iteration whose stats came out was checkpointed; the killed one may have
    // completed one more before the signal.
    EXPECT_GE(resumed.version, completed);
    EXPECT_LE(resumed.version, completed + 1);
    bool compared = false;
    for (const PolicyParams& p : before) {
      if (p.version == resumed.version) {
        EXPECT_TRUE(samePolicy(p, resumed)) << "policy version " << p.version << " differs";
        compared = true;
      }
    }
    // The instance published version `completed` before its stats; only a kill between
    // a checkpoint and its publication leaves nothing to compare with.
    EXPECT_TRUE(compared || resumed.version == completed + 1);
    EXPECT_EQ(loadPolicyFile(output + "/policy.trpo").theta,
              Eigen::Map<const Eigen::VectorXd>(resumed.theta.data(), resumed.theta.size()));
    EXPECT_EQ(progressIterations(progress), range(1, static_cast<int>(resumed.version)));
    // It continues with the next iteration (within one ~timeout retry, 20 s, should
    // the first batch after the restart be lost on a connection not yet made).
    ASSERT_TRUE(test::spinUntil([&] { return !stats.empty(); }, 60.0));
    EXPECT_EQ(stats.front().iteration, resumed.version + 1);
  }

  // The last instance trains to the end by itself and exits.
  int status = -1;
  bool exited = false;
  ASSERT_TRUE(test::spinUntil(
      [&] { return exited || (exited = ::waitpid(learner, &status, WNOHANG) == learner); }, 60.0));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  EXPECT_EQ(progressIterations(progress), range(1, 10));
  const PolicyFileContents final_policy = loadPolicyFile(output + "/policy.trpo");
  EXPECT_EQ(final_policy.policy_version, 10U);
  ASSERT_FALSE(policies[instance].empty());
  const PolicyParams& last = policies[instance].back();
  EXPECT_EQ(last.version, 10U);
  EXPECT_EQ(final_policy.theta, Eigen::Map<const Eigen::VectorXd>(last.theta.data(), last.theta.size()));
  std::filesystem::remove_all(output);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "resume_test"); }
