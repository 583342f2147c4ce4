// A learner killed with SIGKILL mid-training and started again on the same output
// folder resumes at the last completed iteration with a bit-identical policy; the
// checkpoint is never left half-written (every restart loads it), nor is any temporary
// file left behind; progress.csv ends with each iteration exactly once.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <trpo_ros/PolicyParams.h>

#include "deploy_helpers.h"
#include "train_helpers.h"
#include "trpo_ros/core/policy_file.h"

namespace trpo_ros {
namespace {

// The /policy messages one learner instance published, from a subscription of its own
// (so nothing a killed instance sent can be mistaken for the next one's).
class PolicyLog {
 public:
  explicit PolicyLog(ros::NodeHandle& node)
      : subscriber_(node.subscribe<PolicyParams>(
            "/policy", 100, [this](const PolicyParams::ConstPtr& msg) { policies_.push_back(*msg); })) {}
  const std::vector<PolicyParams>& policies() const { return policies_; }
  /// Newest version received, or -1.
  long newest() const { return policies_.empty() ? -1 : static_cast<long>(policies_.back().version); }

 private:
  std::vector<PolicyParams> policies_;
  ros::Subscriber subscriber_;
};

// Iteration numbers of progress.csv's rows (its first column).
std::vector<int> progressIterations(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<int> iterations;
  std::getline(in, line);  // header
  while (std::getline(in, line)) iterations.push_back(std::stoi(line.substr(0, line.find(','))));
  return iterations;
}

// The policy versions a learner's log reports resuming at, in order ("learner: resumed
// from ... at iteration N, policy version V, ...", LearnerRos::resumeOrStart).
std::vector<long> resumedVersions(const std::string& log_text) {
  const std::string marker = "learner: resumed from ", version = "policy version ";
  std::vector<long> versions;
  for (std::size_t at = log_text.find(marker); at != std::string::npos;
       at = log_text.find(marker, at + 1)) {
    const std::size_t v = log_text.find(version, at);
    if (v == std::string::npos) break;
    versions.push_back(std::stol(log_text.substr(v + version.size())));
  }
  return versions;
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
  bool overlap = true;  // the learner's default
  node.getParam("/learner/overlap_value_fit", overlap);
  const std::string progress = output + "/progress.csv";
  // Every instance's output, shown when an assertion about it fails.
  const std::string log = output + ".learner.log";
  const auto learnerOutput = [&] {
    return "\nlearner output (" + log + "):\n" + test::fileBytes(log);
  };

  // The instances that get killed never run out of iterations; the last one is given
  // three more than it resumes from (~iterations is read at start), trains them and exits.
  node.setParam("/learner/iterations", 1000);
  auto log_of_instance = std::make_unique<PolicyLog>(node);
  pid_t learner = test::startLearner(log);
  ASSERT_GT(learner, 0);
  long start_version = 0;  // the policy version the running instance started from
  int final_iterations = 0;
  const std::vector<double> kill_delays = {0.0, 0.12, 0.25};  // s after a new policy
  for (std::size_t kill = 0; kill < kill_delays.size(); ++kill) {
    // Let this instance complete at least two iterations, then kill it at a moment that
    // varies from run to run (gathering, updating or writing).
    ASSERT_TRUE(test::spinUntil([&] { return log_of_instance->newest() >= start_version + 2; }, 60.0))
        << "instance " << kill << " does not train" << learnerOutput();
    test::spinFor(kill_delays[kill]);
    ASSERT_EQ(::kill(learner, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(learner, &status, 0), learner);
    // A row is written before its checkpoint: the checkpoint holds `rows` or `rows - 1`
    // iterations; and every policy published was checkpointed first, except with
    // ~overlap_value_fit, where the newest may be the one whose value fit was running
    // (published before its checkpoint, redone on resume).
    const long rows = static_cast<long>(progressIterations(progress).size());
    const std::vector<PolicyParams> before = log_of_instance->policies();
    log_of_instance.reset();

    // Start again on the same folder; it must publish the checkpoint's policy.
    if (kill + 1 == kill_delays.size()) {
      final_iterations = static_cast<int>(rows) + 3;
      node.setParam("/learner/iterations", final_iterations);
    }
    const std::size_t resumes = resumedVersions(test::fileBytes(log)).size();
    log_of_instance = std::make_unique<PolicyLog>(node);
    learner = test::startLearner(log);
    ASSERT_GT(learner, 0);
    // The version it resumed at comes from its log, not from the first /policy received:
    // a subscriber that connects late gets only the newest (latched) policy, and with
    // ~overlap_value_fit the next one follows within one policy step.
    ASSERT_TRUE(test::spinUntil(
        [&] {
          return log_of_instance->newest() >= 0 &&
                 resumedVersions(test::fileBytes(log)).size() > resumes;
        },
        30.0))
        << "the restarted learner did not resume or published no policy" << learnerOutput();
    const long version = resumedVersions(test::fileBytes(log)).back();
    const std::vector<PolicyParams> seen = log_of_instance->policies();
    EXPECT_GE(static_cast<long>(seen.front().version), version)
        << "the restarted learner published a policy older than its checkpoint's";
    EXPECT_TRUE(version == rows || version == rows - 1)
        << "resumed at version " << version << " with " << rows << " rows in progress.csv";
    ASSERT_FALSE(before.empty());
    EXPECT_GE(version + (overlap ? 1 : 0), static_cast<long>(before.back().version));
    // The resumed policy as published (when this subscription received it) is the one
    // the killed instance published under that version, bit for bit. (A kill between a
    // checkpoint and its publication leaves none to compare.)
    const auto resumed = std::find_if(seen.begin(), seen.end(),
                                      [&](const PolicyParams& p) { return static_cast<long>(p.version) == version; });
    const auto same = std::find_if(before.begin(), before.end(),
                                   [&](const PolicyParams& p) { return static_cast<long>(p.version) == version; });
    if (same == before.end()) {
      EXPECT_GT(version, static_cast<long>(before.back().version));
    } else if (resumed != seen.end()) {
      EXPECT_TRUE(samePolicy(*same, *resumed)) << "policy version " << version << " differs";
    }
    // The files were cut back to the checkpoint (the instance may have done its next
    // iteration since, so they may be further on, never with an iteration twice).
    const PolicyFileContents file = loadPolicyFile(output + "/policy.trpo");
    if (resumed != seen.end() && static_cast<long>(file.policy_version) == version) {
      EXPECT_EQ(file.theta,
                Eigen::Map<const Eigen::VectorXd>(resumed->theta.data(), resumed->theta.size()));
    } else {
      EXPECT_GE(static_cast<long>(file.policy_version), version);
    }
    const std::vector<int> iterations = progressIterations(progress);
    EXPECT_GE(static_cast<long>(iterations.size()), version);
    EXPECT_EQ(iterations, range(1, static_cast<int>(iterations.size())));
    start_version = version;
  }

  // The last instance trains to the end by itself and exits.
  int status = -1;
  bool exited = false;
  ASSERT_TRUE(test::spinUntil(
      [&] { return exited || (exited = ::waitpid(learner, &status, WNOHANG) == learner); }, 60.0))
      << learnerOutput();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status << learnerOutput();
  EXPECT_EQ(progressIterations(progress), range(1, final_iterations));
  const PolicyFileContents final_policy = loadPolicyFile(output + "/policy.trpo");
  EXPECT_EQ(final_policy.policy_version, static_cast<std::uint32_t>(final_iterations));
  // Each restart removed what a killed write left; the last instance ended cleanly.
  std::set<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(output)) {
    files.insert(entry.path().filename().string());
  }
  EXPECT_EQ(files, (std::set<std::string>{"checkpoint.bin", "policy.trpo", "progress.csv",
                                          "settings.yaml"}));
  if (!HasFailure()) {
    std::filesystem::remove_all(output);
    std::filesystem::remove(log);
  }
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "resume_test"); }
