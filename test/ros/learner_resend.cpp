// The learner asks again when nothing arrives: the test is its only worker and answers
// only the second copy of each request (the first one, or its batch, is "lost"), so an
// update succeeds only because the request was sent again. Each answer is preceded by
// the previous version's batch sent once more (a late duplicate): the update never uses
// it, as the exact step counts show.
#include <filesystem>
#include <future>
#include <map>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <trpo_ros/PolicyParams.h>
#include <trpo_ros/SampleRequest.h>
#include <trpo_ros/TrajectoryBatch.h>

#include "deploy_helpers.h"
#include "train_helpers.h"
#include "trpo_ros/ros/batch_conversions.h"
#include "trpo_ros/ros/policy_conversions.h"
#include "trpo_ros/sim/samplers.h"

namespace trpo_ros {
namespace {

// A worker inside the test: the learner's protocol (rollout_ros.h), answering only the
// second copy of each request.
class ForgetfulWorker {
 public:
  explicit ForgetfulWorker(ros::NodeHandle& node)
      : environment_(makeEnvironment()),
        trajectories_(node.advertise<TrajectoryBatch>("/trajectories", 10)),
        policy_(node.subscribe<PolicyParams>("/policy", 1,
                                             [this](const PolicyParams::ConstPtr& msg) {
                                               policy_contents_ = fromMsg(*msg);
                                               have_policy_ = true;
                                             })),
        requests_(node.subscribe<SampleRequest>("/learner/sample_request", 100,
                                                [this](const SampleRequest::ConstPtr& msg) {
                                                  onRequest(*msg);
                                                })) {}

  /// Connected both ways: the learner takes our batches, we have its policy and its
  /// (latched) idle request.
  bool connected() const { return trajectories_.getNumSubscribers() > 0 && have_policy_ && idle_seen_; }
  /// Copies received of each (policy version, request id).
  const std::map<std::pair<std::uint32_t, std::uint32_t>, int>& copies() const { return copies_; }

 private:
  static Environment makeEnvironment() {
    EnvironmentSettings settings;
    settings.task = "cartpole";
    return Environment(settings);
  }

  void onRequest(const SampleRequest& request) {
    if (request.mode.empty()) {
      idle_seen_ = true;
      return;
    }
    ASSERT_EQ(request.mode, "single_path");
    const int copy = ++copies_[{request.policy_version, request.request_id}];
    if (copy != 2) return;  // the first copy is "lost"; later ones are late repeats
    ASSERT_TRUE(have_policy_ && policy_contents_.policy_version == request.policy_version)
        << "the learner asks for version " << request.policy_version << " before publishing it";
    if (!last_answer_.worker.empty()) trajectories_.publish(last_answer_);  // an old version
    StochasticPolicy policy = makePolicy(policy_contents_);
    SinglePathSettings settings;
    settings.num_steps = static_cast<int>(request.steps);
    settings.seed = 100 + request.policy_version;
    SinglePathSampler sampler(&environment_, settings);
    ExperienceBatch batch;
    batch.policy_version = request.policy_version;
    sampler.sample(&policy, &batch.paths);
    last_answer_ = toMsg(batch, "/forgetful_worker", "cartpole");
    last_answer_.request_id = request.request_id;
    last_answer_.run_id = request.run_id;
    trajectories_.publish(last_answer_);
  }

  Environment environment_;
  ros::Publisher trajectories_;
  ros::Subscriber policy_, requests_;
  PolicyFileContents policy_contents_;
  bool have_policy_ = false;
  bool idle_seen_ = false;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> copies_;
  TrajectoryBatch last_answer_;
};

TEST(LearnerResend, ALostRequestIsSentAgain) {
  ros::NodeHandle node;
  ASSERT_TRUE(ros::service::waitForService("/learner/update", ros::Duration(30.0)));
  ForgetfulWorker worker(node);
  ASSERT_TRUE(test::spinUntil([&] { return worker.connected(); }, 20.0));

  std::future<Update> pending = std::async(std::launch::async, [] {
    Update update;
    test::callUpdate(3, &update);
    return update;
  });
  ASSERT_TRUE(test::spinUntil(
      [&] { return pending.wait_for(std::chrono::seconds(0)) == std::future_status::ready; },
      100.0));
  const Update update = pending.get();
  ASSERT_TRUE(update.response.success) << update.response.message;
  ASSERT_EQ(update.response.stats.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(update.response.stats[i].policy_version, i + 1);
    // batch_steps of config/cartpole.yaml, from the one answer to each version's request.
    EXPECT_EQ(update.response.stats[i].env_steps, 4000U * (i + 1));
  }
  // One request per version (the whole batch from the one worker), each sent again.
  for (std::uint32_t version = 0; version < 3; ++version) {
    const auto copies = worker.copies().find({version, 1});
    ASSERT_NE(copies, worker.copies().end()) << "no request for version " << version;
    EXPECT_GE(copies->second, 2) << "version " << version;
  }
  std::string output;  // the learner is idle now: its folder can go
  if (node.getParam("/learner/output", output)) std::filesystem::remove_all(output);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "learner_resend_test"); }
