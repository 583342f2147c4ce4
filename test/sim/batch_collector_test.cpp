// The learner's collection protocol (batch_collector.h) without a ROS master: requests
// are recorded, time is a fake clock, answers are genuine cartpole batches. The split
// over workers, the top-up after stragglers, resends after silence, the timeout, what
// is dropped (other run, version, request, repeats, a full batch) or rejected (failed
// conversion, a policy that is not the version's) and the order of the batches kept.
#include "trpo_ros/sim/batch_collector.h"

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/experience_bounds.h"

namespace trpo_ros {
namespace {

class BatchCollectorTest : public ::testing::Test {
 protected:
  BatchCollectorTest() : environment_(cartpole()), policy_(architecture(), 3) {
    settings_.batch_steps = 100;
    settings_.max_request_steps = 1000;
    settings_.timeout = 10.0;
    settings_.run_id = "run-a";
    settings_.task = "cartpole";
    settings_.bounds = experienceBounds(environment_, 20);
  }

  static EnvironmentSettings cartpole() {
    EnvironmentSettings s;
    s.task = "cartpole";
    return s;
  }
  PolicyArchitecture architecture() const {
    PolicyArchitecture a;
    a.distribution = environment_.isDiscrete() ? "categorical" : "gaussian";
    a.observation_size = environment_.observationSize();
    a.action_size = environment_.isDiscrete() ? environment_.numActions() : environment_.controlSize();
    a.hidden_sizes = {8};
    return a;
  }

  std::unique_ptr<BatchCollector> make(std::uint64_t registered = 3) {
    registered_ = registered;
    BatchCollectorHooks hooks;
    hooks.publish = [this](const BatchRequest& r) { sent_.push_back(r); };
    hooks.registered_workers = [this] { return registered_; };
    hooks.now = [this] { return now_; };
    return std::make_unique<BatchCollector>(settings_, hooks);
  }

  /// A genuine batch of `steps` steps sampled with `policy`.
  ExperienceBatch sample(int steps, const StochasticPolicy& policy, std::uint64_t seed) {
    SinglePathSettings s;
    s.num_steps = steps;
    s.seed = seed;
    SinglePathSampler sampler(&environment_, s);
    StochasticPolicy acting = policy;
    ExperienceBatch batch;
    sampler.sample(&acting, &batch.paths);
    return batch;
  }

  BatchCollector::Receipt answer(BatchCollector* c, std::uint32_t request, const std::string& worker,
                                 int steps, std::string* why = nullptr,
                                 const std::string& run = "run-a", std::uint32_t version = 0) {
    BatchAnswer a;
    a.run_id = run;
    a.policy_version = version;
    a.request_id = request;
    a.worker = worker;
    a.amount = static_cast<std::uint64_t>(steps);
    const ExperienceBatch batch = sample(steps, policy_, worker.size() + steps);
    return c->receive(a, [&] { return batch; }, why);
  }

  Environment environment_;
  StochasticPolicy policy_;
  BatchCollectorSettings settings_;
  std::vector<BatchRequest> sent_;
  std::uint64_t registered_ = 3;
  double now_ = 100.0;
};

TEST_F(BatchCollectorTest, FirstRequestIsSplitOverTheExpectedWorkers) {
  settings_.workers = 2;
  auto c = make(/*registered=*/3);
  c->begin(7, policy_);
  ASSERT_EQ(sent_.size(), 1u);
  EXPECT_EQ(sent_[0].policy_version, 7u);
  EXPECT_EQ(sent_[0].request_id, 1u);
  EXPECT_EQ(sent_[0].run_id, "run-a");
  EXPECT_EQ(sent_[0].mode, "single_path");
  EXPECT_EQ(sent_[0].steps, 50u);  // 100 steps over ~workers 2
  c->idle(7);
  EXPECT_EQ(sent_.back().request_id, 0u);
  EXPECT_EQ(sent_.back().mode, "");
  EXPECT_EQ(sent_.back().run_id, "run-a");
}

TEST_F(BatchCollectorTest, ShareIsCappedAndRegisteredWorkersAreTheDefault) {
  settings_.max_request_steps = 30;
  auto c = make(/*registered=*/2);
  c->begin(0, policy_);
  EXPECT_EQ(sent_.back().steps, 30u);  // ceil(100 / 2) = 50, capped at 30
}

TEST_F(BatchCollectorTest, KeepsWhatWasAskedAndDropsTheRest) {
  auto c = make(2);
  c->begin(0, policy_);
  std::string why;
  EXPECT_EQ(answer(c.get(), 1, "w", 10, &why, "run-b"), BatchCollector::Receipt::kDropped);
  EXPECT_NE(why.find("run 'run-b'"), std::string::npos) << why;
  EXPECT_EQ(answer(c.get(), 1, "w", 10, &why, "run-a", 1), BatchCollector::Receipt::kDropped);
  EXPECT_EQ(answer(c.get(), 2, "w", 10, &why), BatchCollector::Receipt::kDropped);  // not sent
  EXPECT_EQ(answer(c.get(), 0, "w", 10, &why), BatchCollector::Receipt::kDropped);
  EXPECT_EQ(answer(c.get(), 1, "w", 10, &why), BatchCollector::Receipt::kKept);
  EXPECT_EQ(answer(c.get(), 1, "w", 20, &why), BatchCollector::Receipt::kDropped);  // repeat
  std::string error;
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kCollecting);
}

TEST_F(BatchCollectorTest, BatchesComeSortedByRequestAndWorker) {
  auto c = make(3);
  c->begin(0, policy_);  // 34 steps each
  ASSERT_EQ(answer(c.get(), 1, "w2", 34), BatchCollector::Receipt::kKept);
  ASSERT_EQ(answer(c.get(), 1, "w0", 30), BatchCollector::Receipt::kKept);
  ASSERT_EQ(answer(c.get(), 1, "w1", 20), BatchCollector::Receipt::kKept);
  std::string error;
  // All three answered, 84 of 100: the rest is asked of the three.
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kCollecting);
  ASSERT_EQ(sent_.size(), 2u);
  EXPECT_EQ(sent_[1].request_id, 2u);
  EXPECT_EQ(sent_[1].steps, 6u);  // ceil(16 / 3)
  ASSERT_EQ(answer(c.get(), 2, "w0", 6), BatchCollector::Receipt::kKept);
  ASSERT_EQ(answer(c.get(), 2, "w1", 10), BatchCollector::Receipt::kKept);
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kComplete);
  // Full: a late answer is dropped, but its worker counts for the next split.
  std::string why;
  EXPECT_EQ(answer(c.get(), 2, "w2", 6, &why), BatchCollector::Receipt::kDropped);
  EXPECT_EQ(why, "the batch is full");
  const std::vector<ExperienceBatch> batches = c->finish();
  ASSERT_EQ(batches.size(), 5u);
  const std::vector<int> steps = {30, 20, 34, 6, 10};  // (1,w0) (1,w1) (1,w2) (2,w0) (2,w1)
  for (std::size_t i = 0; i < steps.size(); ++i) EXPECT_EQ(batches[i].paths.numSteps(), steps[i]);
  EXPECT_EQ(c->senders(), "w0, w1, w2");
  EXPECT_EQ(c->lastWorkers(), 3u);
}

// The README's multi-host set-up: train.launch's 2 local workers are the first split,
// 4 more on another host answer too. Their answers come after the batch is full and
// finished; the next split must count them, or every iteration asks 2 workers' shares
// of all 6 and drops two thirds of what they sample.
TEST_F(BatchCollectorTest, WorkersThatAnsweredAfterTheBatchFinishedShareTheNextSplit) {
  settings_.workers = 2;
  auto c = make(/*registered=*/6);
  c->begin(0, policy_);
  EXPECT_EQ(sent_.back().steps, 50u);
  ASSERT_EQ(answer(c.get(), 1, "rollout_0", 50), BatchCollector::Receipt::kKept);
  ASSERT_EQ(answer(c.get(), 1, "rollout_3", 50), BatchCollector::Receipt::kKept);
  std::string error;
  ASSERT_EQ(c->poll(&error), BatchCollector::Progress::kComplete);
  EXPECT_EQ(c->finish().size(), 2u);
  EXPECT_EQ(c->lastWorkers(), 2u);
  for (const char* late : {"rollout_1", "rollout_2", "rollout_4", "rollout_5"}) {
    EXPECT_EQ(answer(c.get(), 1, late, 50), BatchCollector::Receipt::kDropped) << late;
  }
  // Answers of another run or version, or an idle request's, say nothing of this run.
  answer(c.get(), 1, "stale_a", 50, nullptr, "run-b");
  answer(c.get(), 1, "stale_b", 50, nullptr, "run-a", /*version=*/5);
  EXPECT_EQ(c->lastWorkers(), 6u);
  c->begin(1, policy_);
  EXPECT_EQ(sent_.back().steps, 17u);  // ceil(100 / 6)
  // Late answers of version 0 during version 1's collection count for the one after.
  ASSERT_EQ(answer(c.get(), 1, "rollout_0", 17, nullptr, "run-a", 1), BatchCollector::Receipt::kKept);
  EXPECT_EQ(answer(c.get(), 1, "rollout_0", 50), BatchCollector::Receipt::kDropped);
  EXPECT_EQ(c->lastWorkers(), 6u);
}

TEST_F(BatchCollectorTest, StragglersAreGivenUpAfterTwiceTheFirstAnswersTime) {
  auto c = make(2);
  c->begin(0, policy_);  // 50 steps each
  now_ += 1.5;           // the first answer takes 1.5 s
  ASSERT_EQ(answer(c.get(), 1, "w0", 50), BatchCollector::Receipt::kKept);
  std::string error;
  now_ += 1.9;  // w1 is late, but not by twice 1.5 s yet
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kCollecting);
  EXPECT_EQ(sent_.size(), 1u);
  now_ += 1.2;
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kCollecting);
  ASSERT_EQ(sent_.size(), 2u);
  EXPECT_EQ(sent_[1].request_id, 2u);
  EXPECT_EQ(sent_[1].steps, 50u);  // the rest, from the one worker that answered
  // The straggler's answer to request 1 still counts.
  EXPECT_EQ(answer(c.get(), 1, "w1", 50), BatchCollector::Receipt::kKept);
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kComplete);
  c->finish();
  // The next collection is split over the two that answered, not the registered three.
  registered_ = 3;
  c->begin(1, policy_);
  EXPECT_EQ(sent_.back().steps, 50u);
}

TEST_F(BatchCollectorTest, StragglersWaitAtLeastOneSecond) {
  auto c = make(2);
  c->begin(0, policy_);
  now_ += 0.1;  // twice the first answer's 0.1 s is less than the 1 s floor
  ASSERT_EQ(answer(c.get(), 1, "w0", 50), BatchCollector::Receipt::kKept);
  std::string error;
  now_ += 0.9;
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kCollecting);
  EXPECT_EQ(sent_.size(), 1u);
  now_ += 0.2;
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kCollecting);
  EXPECT_EQ(sent_.size(), 2u);
}

TEST_F(BatchCollectorTest, SilenceResendsTheRequestThenTimesOut) {
  auto c = make(0);  // nobody registered
  c->begin(4, policy_);
  std::string error;
  now_ += 1.9;
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kCollecting);
  EXPECT_EQ(sent_.size(), 1u);
  now_ += 0.2;
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kCollecting);
  ASSERT_EQ(sent_.size(), 2u);
  EXPECT_EQ(sent_[1].request_id, 1u);  // the same request again
  EXPECT_EQ(sent_[1].policy_version, 4u);
  now_ += 1.0;
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kCollecting);
  EXPECT_EQ(sent_.size(), 2u);  // 2 s from the last send, not from the first
  now_ = 100.0 + settings_.timeout;
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kTimedOut);
  EXPECT_NE(error.find("no experience arrived for policy version 4 within 10 s"),
            std::string::npos) << error;
  EXPECT_NE(error.find("got 0 of 100 environment steps"), std::string::npos) << error;
  EXPECT_NE(error.find("Start rollout nodes for task cartpole"), std::string::npos) << error;
}

TEST_F(BatchCollectorTest, RejectsWhatDoesNotConvertOrIsNotTheVersionsPolicy) {
  auto c = make(1);
  c->begin(0, policy_);
  BatchAnswer a;
  a.run_id = "run-a";
  a.request_id = 1;
  a.worker = "bad";
  a.amount = 100;
  std::string why;
  EXPECT_EQ(c->receive(a, []() -> ExperienceBatch { throw std::invalid_argument("wrong shape"); },
                       &why),
            BatchCollector::Receipt::kRejected);
  EXPECT_EQ(why, "wrong shape");
  // Sampled by another policy: its distributions are not version 0's.
  const StochasticPolicy other(architecture(), 99);
  const ExperienceBatch forged = sample(100, other, 1);
  EXPECT_EQ(c->receive(a, [&] { return forged; }, &why), BatchCollector::Receipt::kRejected);
  EXPECT_FALSE(why.empty());
  std::string error;
  now_ += settings_.timeout;
  EXPECT_EQ(c->poll(&error), BatchCollector::Progress::kTimedOut);
  EXPECT_NE(error.find("rejected 2 batches (last: bad: "), std::string::npos) << error;
}

TEST_F(BatchCollectorTest, PrefetchedCollectionIsTakenOverAndCancelledOneIsNot) {
  auto c = make(1);
  c->begin(5, policy_, /*prefetch=*/true);
  ASSERT_EQ(answer(c.get(), 1, "w0", 100, nullptr, "run-a", 5), BatchCollector::Receipt::kKept);
  std::vector<ExperienceBatch> batches;
  double seconds = 0.0;
  std::string error;
  ASSERT_TRUE(c->collect(5, policy_, &batches, &seconds, &error)) << error;
  ASSERT_EQ(batches.size(), 1u);
  EXPECT_EQ(sent_.size(), 2u);  // the request, then idle: no second request
  EXPECT_EQ(sent_.back().request_id, 0u);

  c->begin(6, policy_, /*prefetch=*/true);
  c->cancel();
  EXPECT_EQ(answer(c.get(), 1, "w0", 100, nullptr, "run-a", 6), BatchCollector::Receipt::kDropped);
}

TEST_F(BatchCollectorTest, StopEndsACollection) {
  auto c = make(1);
  c->stop();
  std::vector<ExperienceBatch> batches;
  double seconds = 0.0;
  std::string error;
  EXPECT_FALSE(c->collect(0, policy_, &batches, &seconds, &error));
  EXPECT_EQ(error, "the learner is shutting down");
}

TEST_F(BatchCollectorTest, VineRequestsAskWholeStatesAndEnoughTrunks) {
  settings_.vine = true;
  settings_.vine_settings.num_trunks = 4;
  settings_.vine_settings.trunk_length = 10;
  settings_.vine_settings.q_values_per_batch = 40;
  settings_.vine_settings.actions_per_state = 2;
  settings_.vine_settings.rollout_length = 7;
  settings_.vine_settings.gamma = 0.9;
  auto c = make(3);
  c->begin(0, policy_);
  const BatchRequest& r = sent_.back();
  EXPECT_EQ(r.mode, "vine");
  EXPECT_EQ(r.vine_q_values, 14u);  // ceil(40 / 3) = 14 Q-values: 7 states of K = 2
  EXPECT_EQ(r.vine_actions_per_state, 2u);
  EXPECT_EQ(r.vine_trunks, 2u);     // ceil(4 x 14 / 40)
  EXPECT_EQ(r.vine_trunk_length, 10u);
  EXPECT_EQ(r.vine_rollout_length, 7u);
  EXPECT_EQ(r.vine_gamma, 0.9);
  EXPECT_EQ(c->batchAmount(), 40u);
}

TEST(NewRunId, IsSixteenHexDigitsAndNewEachTime) {
  const std::string a = newRunId(), b = newRunId();
  EXPECT_EQ(a.size(), 16u);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos) << a;
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
