// ~overlap_value_fit (issue 12): the learner publishes the new policy and requests the
// next batch as soon as the policy step is done, and fits the value function while the
// workers sample. Fed the same recorded batches, a learner with the overlap and one
// without write the same checkpoint.bin and policy.trpo, bit for bit, and the same
// progress.csv but for its time columns; with the overlap the next request does come
// before the iteration's stats. And a commit that fails after the early publication
// (checkpoint.bin cannot be replaced) takes it back: /policy shows the policy of
// policy.trpo again, and the files stay at the last completed iteration.
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <trpo_ros/PolicyParams.h>
#include <trpo_ros/SampleRequest.h>
#include <trpo_ros/TrainingStats.h>
#include <trpo_ros/TrajectoryBatch.h>

#include "deploy_helpers.h"
#include "train_helpers.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/ros/batch_conversions.h"
#include "trpo_ros/ros/policy_conversions.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/samplers.h"

namespace trpo_ros {
namespace {

namespace fs = std::filesystem;

/// progress.csv without the columns whose names end in "seconds" (wall clock).
std::string progressWithoutTimes(const fs::path& path) {
  std::ifstream in(path);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream row(line);
    std::string field;
    while (std::getline(row, field, ',')) fields.push_back(field);
    if (keep.empty()) {
      for (const std::string& name : fields) {
        keep.push_back(name.size() < 7 || name.compare(name.size() - 7, 7, "seconds") != 0);
      }
    }
    for (std::size_t i = 0; i < fields.size() && i < keep.size(); ++i) {
      if (keep[i]) out += fields[i] + ",";
    }
    out += "\n";
  }
  return out;
}

/// One recorded worker: a cart-pole batch sampled once with the learner's first policy
/// is the answer to every request of the current version (restamped), so every run of
/// the learner gets the same data whatever its timing. It logs, in arrival order, the
/// requests' versions and the stats' iterations, and keeps the newest /policy.
class RecordedWorker {
 public:
  RecordedWorker() {
    EnvironmentSettings settings;
    settings.task = "cartpole";
    environment_ = std::make_unique<Environment>(settings);
    publisher_ = node_.advertise<TrajectoryBatch>("/trajectories", 8);
    // One callback queue for all three, so the log keeps the order in which they came.
    policy_subscriber_ = node_.subscribe("/policy", 10, &RecordedWorker::onPolicy, this);
    request_subscriber_ =
        node_.subscribe("/learner/sample_request", 10, &RecordedWorker::onRequest, this);
    stats_subscriber_ = node_.subscribe("/learner/stats", 100, &RecordedWorker::onStats, this);
  }

  /// Forgets the last learner (its versions, answers and log), keeps the recording.
  void reset() {
    policy_.reset();
    answered_.clear();
    events_.clear();
  }
  /// "r<version>" per request with steps, "s<iteration>" per stats message, in order.
  const std::vector<std::string>& events() const { return events_; }
  const PolicyParams::ConstPtr& policy() const { return policy_; }

 private:
  void onPolicy(const PolicyParams::ConstPtr& msg) {
    policy_ = msg;
    answered_.clear();  // a policy published again is answered again (as rollout nodes do)
    if (recorded_.paths.numSteps() == 0) {
      StochasticPolicy policy = makePolicy(fromMsg(*msg));
      SinglePathSettings settings;
      settings.num_steps = kBatchSteps;
      SinglePathSampler sampler(environment_.get(), settings);
      sampler.sample(&policy, &recorded_.paths);
    }
    answer();
  }
  void onRequest(const SampleRequest::ConstPtr& msg) {
    if (msg->steps > 0) events_.push_back("r" + std::to_string(msg->policy_version));
    // A request sent again means the learner heard no answer (one published before its
    // /trajectories subscription had connected is lost): answered again, as rollout
    // nodes do.
    answered_.erase(std::make_pair(msg->policy_version, msg->request_id));
    request_ = msg;
    answer();
  }
  void onStats(const TrainingStats::ConstPtr& msg) {
    events_.push_back("s" + std::to_string(msg->iteration));
  }
  // Answers the request once the policy of its version is here (as a rollout node).
  void answer() {
    if (!request_ || !policy_ || recorded_.paths.numSteps() == 0 || request_->steps == 0 ||
        request_->policy_version != policy_->version) {
      return;
    }
    const auto key = std::make_pair(request_->policy_version, request_->request_id);
    if (!answered_.insert(key).second) return;
    // The same states and actions, with the distributions of the asked version (the
    // learner screens them against it).
    ExperienceBatch batch = recorded_;
    const StochasticPolicy policy = makePolicy(fromMsg(*policy_));
    Eigen::MatrixXd normalized;
    policy.normalizer().normalizeBatch(batch.paths.observations, &normalized);
    policy.distributions(policy.theta(), normalized, &batch.paths.distributions);
    TrajectoryBatch msg = toMsg(batch, "/recorded", "cartpole");
    msg.policy_version = request_->policy_version;
    msg.request_id = request_->request_id;
    msg.run_id = request_->run_id;
    publisher_.publish(msg);
  }

 public:
  static constexpr int kBatchSteps = 2000;

 private:
  std::unique_ptr<Environment> environment_;
  ros::NodeHandle node_;
  ros::Publisher publisher_;
  ros::Subscriber policy_subscriber_, request_subscriber_, stats_subscriber_;
  ExperienceBatch recorded_;
  PolicyParams::ConstPtr policy_;
  SampleRequest::ConstPtr request_;
  std::set<std::pair<std::uint32_t, std::uint32_t>> answered_;
  std::vector<std::string> events_;
};

class LearnerOverlapTest : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(node_.getParam("/learner/output", folder_));
    base_ = folder_ + "/" + testing::UnitTest::GetInstance()->current_test_info()->name();
    worker_ = std::make_unique<RecordedWorker>();
  }
  void TearDown() override {
    node_.setParam("/learner/output", folder_);  // train() points it into base_
    if (!HasFailure()) fs::remove_all(base_);    // kept with the learners' logs otherwise
  }

  /// Runs an auto learner for `iterations` into base_/name; returns its exit status.
  int train(const std::string& name, bool overlap, int iterations,
            const std::function<void()>& during = {}) {
    const std::string output = base_ + "/" + name;
    fs::create_directories(base_);
    node_.setParam("/learner/output", output);
    node_.setParam("/learner/overlap_value_fit", overlap);
    node_.setParam("/learner/iterations", iterations);
    worker_->reset();
    const pid_t learner = test::startLearner(base_ + "/" + name + ".log");
    EXPECT_GT(learner, 0);
    int status = -1;
    bool exited = false;
    const bool ended = test::spinUntil(
        [&] {
          if (during) during();
          return exited || (exited = ::waitpid(learner, &status, WNOHANG) == learner);
        },
        120.0);
    if (!ended) {
      ::kill(learner, SIGKILL);
      ::waitpid(learner, &status, 0);
      ADD_FAILURE() << name << ": the learner did not finish; its log:\n"
                    << test::fileBytes(base_ + "/" + name + ".log");
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  ros::NodeHandle node_;
  std::string folder_;  ///< the .test file's ~output
  std::string base_;    ///< this test's part of it
  std::unique_ptr<RecordedWorker> worker_;
};

constexpr int kIterations = 6;

TEST_F(LearnerOverlapTest, SameOutputsWithAndWithoutOverlap) {
  ASSERT_EQ(train("sequential", false, kIterations), 0)
      << test::fileBytes(base_ + "/sequential.log");
  const std::vector<std::string> sequential_events = worker_->events();
  ASSERT_EQ(train("overlapped", true, kIterations), 0)
      << test::fileBytes(base_ + "/overlapped.log");
  const std::vector<std::string> overlapped_events = worker_->events();

  const fs::path a = base_ + "/sequential", b = base_ + "/overlapped";
  const std::string checkpoint = test::fileBytes(a / "checkpoint.bin");
  ASSERT_FALSE(checkpoint.empty());
  EXPECT_EQ(checkpoint, test::fileBytes(b / "checkpoint.bin"));
  EXPECT_EQ(test::fileBytes(a / "policy.trpo"), test::fileBytes(b / "policy.trpo"));
  EXPECT_EQ(loadPolicyFile((b / "policy.trpo").string()).policy_version,
            static_cast<std::uint32_t>(kIterations));
  const std::string progress = progressWithoutTimes(a / "progress.csv");
  EXPECT_EQ(std::count(progress.begin(), progress.end(), '\n'), kIterations + 1);
  EXPECT_EQ(progress, progressWithoutTimes(b / "progress.csv"));

  // With the overlap, the request of version k (sampled by the policy of iteration k)
  // comes before the stats of iteration k, which follow the value fit; the last
  // iteration has no next one to overlap. The stats of the last iteration may be lost
  // when the learner exits, so only those received are checked.
  const auto position = [](const std::vector<std::string>& events, const std::string& what) {
    const auto it = std::find(events.begin(), events.end(), what);
    return it == events.end() ? -1 : static_cast<long>(it - events.begin());
  };
  for (int k = 1; k < kIterations; ++k) {
    const long request = position(overlapped_events, "r" + std::to_string(k));
    const long stats = position(overlapped_events, "s" + std::to_string(k));
    ASSERT_GE(request, 0) << "no request of version " << k;
    if (stats >= 0) {
      EXPECT_LT(request, stats) << "iteration " << k << " did not overlap";
    }
  }
  EXPECT_EQ(position(overlapped_events, "r" + std::to_string(kIterations)), -1);
  EXPECT_EQ(position(sequential_events, "r" + std::to_string(kIterations)), -1);
}

TEST_F(LearnerOverlapTest, FailedCommitAfterEarlyPublicationTakesItBack) {
  node_.setParam("/learner/max_failed_iterations", 2);
  node_.setParam("/learner/timeout", 10.0);
  const fs::path output = base_ + "/failing";
  bool blocked = false;
  // Once the second iteration's row is written, checkpoint.bin becomes a folder: the
  // rename of every later checkpoint fails (as on a broken disk), after the early
  // publication.
  const int status = train("failing", true, 20, [&] {
    if (blocked || fs::is_directory(output / "checkpoint.bin")) return;
    const std::string text = test::fileBytes(output / "progress.csv");
    if (std::count(text.begin(), text.end(), '\n') < 3) return;
    std::error_code ignored;
    fs::remove(output / "checkpoint.bin", ignored);
    blocked = fs::create_directory(output / "checkpoint.bin", ignored);
  });
  node_.deleteParam("/learner/max_failed_iterations");
  node_.deleteParam("/learner/timeout");
  ASSERT_TRUE(blocked);
  EXPECT_EQ(status, 1) << "the learner should give up after 2 failed iterations";
  const PolicyFileContents saved = loadPolicyFile((output / "policy.trpo").string());
  // The folder may have come in time to fail the commit of the second iteration.
  EXPECT_GE(saved.policy_version, 1u);
  const std::string progress = progressWithoutTimes(output / "progress.csv");
  EXPECT_EQ(std::count(progress.begin(), progress.end(), '\n'),
            static_cast<long>(saved.policy_version) + 1);
  // Each failed attempt had published version saved + 1 early (the worker sampled it);
  // the last word on /policy is the committed policy.
  const std::vector<std::string>& events = worker_->events();
  EXPECT_NE(std::find(events.begin(), events.end(), "r" + std::to_string(saved.policy_version + 1)),
            events.end());
  ASSERT_TRUE(worker_->policy());
  EXPECT_EQ(worker_->policy()->version, saved.policy_version);
  EXPECT_EQ(Eigen::Map<const Eigen::VectorXd>(worker_->policy()->theta.data(),
                                              worker_->policy()->theta.size()),
            saved.theta);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  return trpo_ros::test::testMain(argc, argv, "learner_overlap_test");
}
