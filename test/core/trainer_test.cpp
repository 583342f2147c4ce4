#include "trpo_ros/core/trainer.h"

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "trpo_ros/core/policy_file.h"

namespace trpo_ros {
namespace {

bool bitEqual(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

std::vector<std::uint8_t> fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
}

/// A 1-D unstable linear system to balance: s' = 1.1 s + 0.2 a, reward 1 - s'^2 per
/// step, terminated when |s'| > 2, truncated after 30 steps. Observation [s, 5 s]
/// (the scaled copy gives the normaliser something to do). A random policy falls
/// within a few steps; balancing earns up to 30.
class Balance {
 public:
  static constexpr int kHorizon = 30;

  explicit Balance(std::uint64_t seed) : rng_(seed) {}

  /// `steps` steps of the policy from the current state (episodes continue across
  /// calls, as a worker's do); the last segment is cut at the batch end.
  PathBatch sample(StochasticPolicy* policy, int steps) {
    if (!started_) reset();
    PathBatch b;
    b.observations.resize(2, steps);
    b.actions.resize(1, steps);
    b.rewards.resize(steps);
    b.distributions.resize(2, steps);
    std::vector<Eigen::Vector2d> finals;
    Eigen::Matrix<double, 1, 1> noise, action;
    Eigen::Vector2d distribution;
    for (int t = 0; t < steps; ++t) {
      const Eigen::Vector2d o = observation();
      noise(0) = normal_(rng_);
      policy->act(o, noise, distribution, action);
      b.observations.col(t) = o;
      b.actions.col(t) = action;
      b.distributions.col(t) = distribution;
      state_ = 1.1 * state_ + 0.2 * action(0);
      ++step_;
      b.rewards(t) = 1.0 - state_ * state_;
      episode_return_ += b.rewards(t);
      const bool terminal = std::abs(state_) > 2.0;
      const bool truncated = step_ == kHorizon;
      if (terminal || truncated || t == steps - 1) {
        b.segment_ends.push_back(t + 1);
        b.segment_terminal.push_back(terminal);
        finals.push_back(observation());
      }
      if (terminal || truncated) {
        b.episode_returns.push_back(episode_return_);
        reset();
      }
    }
    b.final_observations.resize(2, static_cast<Eigen::Index>(finals.size()));
    for (std::size_t i = 0; i < finals.size(); ++i) b.final_observations.col(i) = finals[i];
    b.simulator_steps = static_cast<std::uint64_t>(steps);
    return b;
  }

 private:
  Eigen::Vector2d observation() const { return Eigen::Vector2d(state_, 5.0 * state_); }
  void reset() {
    started_ = true;
    state_ = std::uniform_real_distribution<double>(-0.5, 0.5)(rng_);
    step_ = 0;
    episode_return_ = 0.0;
  }

  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  bool started_ = false;
  double state_ = 0.0;
  int step_ = 0;
  double episode_return_ = 0.0;
};

PolicyArchitecture balanceArchitecture() {
  PolicyArchitecture a;
  a.distribution = "gaussian";
  a.observation_size = 2;
  a.action_size = 1;
  a.hidden_sizes = {8};
  return a;
}

TrainerSettings smallSettings() {
  TrainerSettings s;
  s.value_function.hidden_sizes = {16};
  return s;
}

ExperienceBatch singlePathBatch(const Trainer& trainer, Balance* task, int steps) {
  StochasticPolicy sampler = trainer.policy();
  ExperienceBatch batch;
  batch.policy_version = trainer.policyVersion();
  batch.paths = task->sample(&sampler, steps);
  return batch;
}

void expectUpdateThrows(Trainer* trainer, const std::vector<ExperienceBatch>& batches,
                        const std::string& fragment) {
  const Eigen::VectorXd theta = trainer->policy().theta();
  const double count = trainer->policy().normalizer().count();
  const std::uint32_t version = trainer->policyVersion();
  try {
    trainer->update(batches);
    ADD_FAILURE() << "accepted batches that should fail with '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
  EXPECT_TRUE(bitEqual(trainer->policy().theta(), theta));
  EXPECT_EQ(trainer->policy().normalizer().count(), count);
  EXPECT_EQ(trainer->policyVersion(), version);
}

/// `iterations` updates of `trainer` on fresh 1000-step batches of `task`.
std::vector<IterationResult> trainOnBalance(Trainer* trainer, Balance* task, int iterations) {
  std::vector<IterationResult> results;
  for (int i = 0; i < iterations; ++i) {
    results.push_back(trainer->update({singlePathBatch(*trainer, task, 1000)}));
  }
  return results;
}

/// Mean return of the last three iterations.
double lastThreeReturns(const std::vector<IterationResult>& results) {
  const std::size_t n = results.size();
  return (results[n - 1].mean_return + results[n - 2].mean_return + results[n - 3].mean_return) /
         3.0;
}

TEST(Trainer, SinglePathImprovesTheMeanReturn) {
  Trainer trainer(balanceArchitecture(), smallSettings(), 1);
  Balance task(2);
  const std::vector<IterationResult> results = trainOnBalance(&trainer, &task, 15);
  for (int i = 0; i < 15; ++i) {
    const IterationResult& r = results[i];
    ASSERT_EQ(r.iteration, static_cast<std::uint64_t>(i + 1));
    ASSERT_EQ(r.policy_version, static_cast<std::uint32_t>(i + 1));
    EXPECT_TRUE(r.trpo.accepted) << r.trpo.message;
    EXPECT_LE(r.trpo.mean_kl, 0.01);
    EXPECT_TRUE(std::isfinite(r.value_loss));
  }
  // Measured: 5.0 over the first three iterations, 29.2 (of at most 30) over the last three.
  const double first = (results[0].mean_return + results[1].mean_return +
                        results[2].mean_return) / 3.0;
  EXPECT_LT(first, 10.0);
  EXPECT_GT(lastThreeReturns(results), 25.0);
  EXPECT_EQ(trainer.envSteps(), 15u * 1000u);
}

// orthogonal_init reaches both networks: each starts from Mlp's orthogonal draw, and the
// policy still learns the task from it.
TEST(Trainer, OrthogonalInitStartsBothNetworksOrthogonalAndLearns) {
  TrainerSettings settings = smallSettings();
  settings.orthogonal_init = true;
  Trainer trainer(balanceArchitecture(), settings, 1);
  const Trainer normc(balanceArchitecture(), smallSettings(), 1);

  const StochasticPolicy& policy = trainer.policy();
  Eigen::VectorXd expected_policy;
  policy.network().initialize(1, balanceArchitecture().output_scale, &expected_policy,
                              WeightInit::kOrthogonal);
  EXPECT_EQ(policy.theta().head(policy.numNetworkParameters()), expected_policy);
  EXPECT_NE(policy.theta(), normc.policy().theta());
  EXPECT_EQ(policy.theta().tail(1), normc.policy().theta().tail(1));  // log std

  const ValueFunctionState& value = trainer.valueFunction().state();
  Eigen::VectorXd expected_value;
  const Mlp value_network(MlpLayout{2, {16}, 1});
  value_network.initialize(value.seed, ValueFunctionSettings().output_scale, &expected_value,
                           WeightInit::kOrthogonal);
  EXPECT_EQ(value.theta, expected_value);
  EXPECT_EQ(value.seed, normc.valueFunction().state().seed);
  EXPECT_NE(value.theta, normc.valueFunction().state().theta);

  Balance task(2);
  EXPECT_GT(lastThreeReturns(trainOnBalance(&trainer, &task, 15)), 25.0);
}

TEST(Trainer, NormaliserIsUpdatedBeforeTheStep) {
  Trainer trainer(balanceArchitecture(), smallSettings(), 1);
  Balance task(5);
  const ExperienceBatch batch = singlePathBatch(trainer, &task, 400);
  const IterationResult r = trainer.update({batch});
  const ObservationNormalizer& n = trainer.policy().normalizer();
  EXPECT_EQ(n.count(), 400.0);
  const Eigen::VectorXd mean = batch.paths.observations.rowwise().mean();
  EXPECT_LT((n.mean() - mean).cwiseAbs().maxCoeff(), 1e-12);
  // The behaviour policy normalised with the identity; the step used the batch's stats.
  EXPECT_GT(r.behaviour_kl, 0.0);

  TrainerSettings off = smallSettings();
  off.normalize_observations = false;
  Trainer raw(balanceArchitecture(), off, 1);
  const IterationResult r2 = raw.update({singlePathBatch(raw, &task, 400)});
  EXPECT_EQ(raw.policy().normalizer().count(), 0.0);
  EXPECT_LT(r2.behaviour_kl, 1e-20);  // old policy recomputed = behaviour policy
}

// normalize_as_sampled: the step starts from the behaviour policy itself, and the batch
// still reaches the statistics, once, after the step.
TEST(Trainer, NormalizeAsSampledStepsFromTheBehaviourPolicy) {
  TrainerSettings settings = smallSettings();
  settings.normalize_as_sampled = true;
  Trainer as_sampled(balanceArchitecture(), settings, 1);
  Trainer merged_first(balanceArchitecture(), smallSettings(), 1);
  Balance task(5);
  const ExperienceBatch batch = singlePathBatch(as_sampled, &task, 400);
  const IterationResult r = as_sampled.update({batch});
  const IterationResult r_first = merged_first.update({batch});
  EXPECT_LT(r.behaviour_kl, 1e-12);  // rounding only: act() and the batch forward pass
  EXPECT_GT(r_first.behaviour_kl, 1e-6);
  const ObservationNormalizer& n = as_sampled.policy().normalizer();
  EXPECT_EQ(n.count(), 400.0);
  EXPECT_EQ(n.mean(), merged_first.policy().normalizer().mean());
  EXPECT_EQ(n.m2(), merged_first.policy().normalizer().m2());
  // A different step from the same data: the surrogate saw other inputs.
  EXPECT_TRUE(r.trpo.accepted) << r.trpo.message;
  EXPECT_NE(as_sampled.policy().theta(), merged_first.policy().theta());

  const std::vector<IterationResult> results = trainOnBalance(&as_sampled, &task, 14);
  for (const IterationResult& ri : results) EXPECT_LT(ri.behaviour_kl, 1e-12);
  EXPECT_GT(lastThreeReturns(results), 25.0);  // it still learns to balance
  EXPECT_EQ(as_sampled.policy().normalizer().count(), 400.0 + 14 * 1000.0);

  // The merge after the step's copies is still all or nothing.
  const std::vector<std::uint8_t> before = as_sampled.checkpointBytes();
  ExperienceBatch absurd = singlePathBatch(as_sampled, &task, 200);
  absurd.paths.observations.setConstant(1e300);
  expectUpdateThrows(&as_sampled, {absurd}, "non-finite");
  EXPECT_EQ(as_sampled.checkpointBytes(), before);
}

/// A contextual bandit for the vine: state s ~ N(0, I_2), 3 actions, reward 1 for the
/// argmax of (s_0, s_1, -s_0 - s_1), else 0. Episodes are one step, so Q(s, a) = r(s, a).
double banditReward(const Eigen::Vector2d& s, int action) {
  const double scores[3] = {s(0), s(1), -s(0) - s(1)};
  int best = 0;
  for (int k = 1; k < 3; ++k) best = scores[k] > scores[best] ? k : best;
  return action == best ? 1.0 : 0.0;
}

/// Expected reward of the policy on fixed states: mean_s sum_k pi(k|s) r(s, k).
double expectedBanditReward(const StochasticPolicy& policy, const Eigen::MatrixXd& states) {
  Eigen::MatrixXd normalized, logits;
  policy.normalizer().normalizeBatch(states, &normalized);
  policy.distributions(policy.theta(), normalized, &logits);
  double total = 0.0;
  for (Eigen::Index n = 0; n < states.cols(); ++n) {
    const Eigen::ArrayXd p = (logits.col(n).array() - logits.col(n).maxCoeff()).exp();
    for (int k = 0; k < 3; ++k) total += p(k) / p.sum() * banditReward(states.col(n), k);
  }
  return total / static_cast<double>(states.cols());
}

TEST(Trainer, VineAllActionsImprovesADiscreteBandit) {
  PolicyArchitecture a;
  a.distribution = "categorical";
  a.observation_size = 2;
  a.action_size = 3;
  a.hidden_sizes = {8};
  TrainerSettings settings = smallSettings();
  settings.trpo.max_kl = 0.05;
  Trainer trainer(a, settings, 3);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform;
  Eigen::MatrixXd eval_states(2, 500);
  for (Eigen::Index i = 0; i < eval_states.size(); ++i) eval_states.data()[i] = normal(rng);
  const double before = expectedBanditReward(trainer.policy(), eval_states);

  const int states = 200;
  for (int i = 0; i < 15; ++i) {
    StochasticPolicy sampler = trainer.policy();
    ExperienceBatch b;
    b.policy_version = trainer.policyVersion();
    PathBatch& p = b.paths;  // the trunk: one-step episodes at the rollout-set states
    VineBatch& v = b.vine;
    p.observations.resize(2, states);
    p.actions.resize(1, states);
    p.rewards.resize(states);
    p.distributions.resize(3, states);
    p.final_observations = Eigen::MatrixXd::Zero(2, states);
    v.actions_per_state = 3;
    v.observations.resize(2, states);
    v.distributions.resize(3, states);
    v.actions.resize(1, 3 * states);
    v.q.resize(3 * states);
    Eigen::Matrix<double, 1, 1> noise, action;
    Eigen::Vector3d distribution;
    for (int s = 0; s < states; ++s) {
      const Eigen::Vector2d o(normal(rng), normal(rng));
      noise(0) = uniform(rng);
      sampler.act(o, noise, distribution, action);
      p.observations.col(s) = o;
      p.actions.col(s) = action;
      p.distributions.col(s) = distribution;
      p.rewards(s) = banditReward(o, static_cast<int>(action(0)));
      p.segment_ends.push_back(s + 1);
      p.segment_terminal.push_back(true);
      p.episode_returns.push_back(p.rewards(s));
      v.observations.col(s) = o;
      v.distributions.col(s) = distribution;
      for (int k = 0; k < 3; ++k) {  // one branch per action: eq. 15
        v.actions(0, 3 * s + k) = k;
        v.q(3 * s + k) = banditReward(o, k);
      }
    }
    p.simulator_steps = 4 * states;
    const IterationResult r = trainer.update({b});
    EXPECT_TRUE(r.trpo.accepted) << r.trpo.message;
    EXPECT_TRUE(std::isnan(r.value_loss));
    EXPECT_EQ(r.samples, 3 * states);
  }
  const double after = expectedBanditReward(trainer.policy(), eval_states);
  // Measured: 0.33 before, 0.96 after.
  EXPECT_NEAR(before, 1.0 / 3.0, 0.05);
  EXPECT_GT(after, 0.7) << "before " << before;
}

TEST(Trainer, VineSelfNormalizedImprovesAContinuousBandit) {
  // r(s, a) = -(a - 2 s)^2, s ~ N(0, 1): the best policy is a = 2 s with no noise.
  PolicyArchitecture a;
  a.distribution = "gaussian";
  a.observation_size = 1;
  a.action_size = 1;
  a.hidden_sizes = {8};
  Trainer trainer(a, smallSettings(), 5);
  std::mt19937_64 rng(6);
  std::normal_distribution<double> normal;
  const int states = 200, k = 4;
  std::vector<double> returns;
  for (int i = 0; i < 15; ++i) {
    StochasticPolicy sampler = trainer.policy();
    ExperienceBatch b;
    b.policy_version = trainer.policyVersion();
    PathBatch& p = b.paths;
    VineBatch& v = b.vine;
    p.observations.resize(1, states);
    p.actions.resize(1, states);
    p.rewards.resize(states);
    p.distributions.resize(2, states);
    p.final_observations = Eigen::MatrixXd::Zero(1, states);
    v.actions_per_state = k;
    v.observations.resize(1, states);
    v.distributions.resize(2, states);
    v.actions.resize(1, k * states);
    v.q.resize(k * states);
    Eigen::Matrix<double, 1, 1> noise, action, o;
    Eigen::Vector2d distribution;
    for (int s = 0; s < states; ++s) {
      o(0) = normal(rng);
      noise(0) = normal(rng);
      sampler.act(o, noise, distribution, action);
      p.observations.col(s) = o;
      p.actions.col(s) = action;
      p.distributions.col(s) = distribution;
      p.rewards(s) = -std::pow(action(0) - 2.0 * o(0), 2);
      p.segment_ends.push_back(s + 1);
      p.segment_terminal.push_back(true);
      p.episode_returns.push_back(p.rewards(s));
      v.observations.col(s) = o;
      v.distributions.col(s) = distribution;
      for (int j = 0; j < k; ++j) {
        noise(0) = normal(rng);
        sampler.act(o, noise, distribution, action);
        v.actions(0, k * s + j) = action(0);
        v.q(k * s + j) = -std::pow(action(0) - 2.0 * o(0), 2);
      }
    }
    const IterationResult r = trainer.update({b});
    EXPECT_TRUE(r.trpo.accepted) << r.trpo.message;
    returns.push_back(r.mean_return);
  }
  // Measured: -4.9 at the start (E[r] = -(4 Var s + 1) = -5), -1.1 over the last three.
  const double last = (returns[12] + returns[13] + returns[14]) / 3.0;
  EXPECT_LT(returns[0], -3.5);
  EXPECT_GT(last, -2.0) << "first " << returns[0];
}

class TrainerCheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/trainer_test_XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    folder_ = pattern;
  }
  void TearDown() override {
    for (const char* name : {"a.ckpt", "b.ckpt", "c.ckpt", "bad.ckpt"}) {
      ::unlink((folder_ + "/" + name).c_str());
    }
    ::rmdir(folder_.c_str());
  }
  std::string folder_;
};

void expectSameState(const Trainer& a, const Trainer& b) {
  EXPECT_TRUE(bitEqual(a.policy().theta(), b.policy().theta()));
  EXPECT_TRUE(bitEqual(a.policy().normalizer().mean(), b.policy().normalizer().mean()));
  EXPECT_TRUE(bitEqual(a.policy().normalizer().stddev(), b.policy().normalizer().stddev()));
  EXPECT_EQ(a.policy().normalizer().count(), b.policy().normalizer().count());
  EXPECT_TRUE(bitEqual(a.valueFunction().theta(), b.valueFunction().theta()));
  EXPECT_TRUE(bitEqual(a.valueFunction().state().adam_v, b.valueFunction().state().adam_v));
  EXPECT_EQ(a.policyVersion(), b.policyVersion());
  EXPECT_EQ(a.iteration(), b.iteration());
  EXPECT_EQ(a.envSteps(), b.envSteps());
}

/// Three more updates of `a` and `b` (a resumed copy of `a`), each on the same `batches()`
/// for both: every update, the state after it and the checkpoints written at the end (in
/// `folder`, b.ckpt and c.ckpt) are identical to the bit.
void expectLockstepUpdates(const std::function<std::vector<ExperienceBatch>()>& batches,
                           const std::string& folder, Trainer* a, Trainer* b) {
  for (int i = 0; i < 3; ++i) {
    const std::vector<ExperienceBatch> next = batches();
    const IterationResult ra = a->update(next);
    const IterationResult rb = b->update(next);
    EXPECT_EQ(ra.trpo.surrogate_after, rb.trpo.surrogate_after);
    EXPECT_EQ(ra.value_loss, rb.value_loss);
    expectSameState(*a, *b);
  }
  a->saveCheckpoint(folder + "/b.ckpt");
  b->saveCheckpoint(folder + "/c.ckpt");
  EXPECT_EQ(fileBytes(folder + "/b.ckpt"), fileBytes(folder + "/c.ckpt"));
}

TEST_F(TrainerCheckpointTest, ResumedTrainerMakesBitIdenticalUpdates) {
  Trainer a(balanceArchitecture(), smallSettings(), 7);
  Balance task1(8), task2(9);  // two workers
  for (int i = 0; i < 3; ++i) {
    a.update({singlePathBatch(a, &task1, 300), singlePathBatch(a, &task2, 200)});
  }
  const std::string path = folder_ + "/a.ckpt";
  a.saveCheckpoint(path);

  Trainer b(balanceArchitecture(), smallSettings(), 12345);  // another seed: overwritten
  b.loadCheckpoint(path);
  expectSameState(a, b);

  // Both continue on the same data: every update is identical to the bit.
  expectLockstepUpdates(
      [&] {
        return std::vector<ExperienceBatch>{singlePathBatch(a, &task1, 300), singlePathBatch(a, &task2, 200)};
      },
      folder_, &a, &b);
}

// With trpo/fvp_threads > 1 the values and GAE run beside the forward pass at theta_old:
// everything the update computes before the Fisher-vector products (whose blocks do
// change the rounding) is bit for bit the one-thread update's.
TEST(Trainer, ThreadsLeaveTheAdvantagesAndTheGradientBitForBit) {
  TrainerSettings two = smallSettings();
  two.trpo.fvp_threads = 2;
  for (int workers : {1, 2}) {
    Trainer a(balanceArchitecture(), smallSettings(), 3), b(balanceArchitecture(), two, 3);
    Balance task(4);
    std::vector<ExperienceBatch> batches;
    for (int w = 0; w < workers; ++w) batches.push_back(singlePathBatch(a, &task, 17000));
    a.update(batches);  // a fitted value function: values that are not all zero
    b.update(batches);
    batches.clear();
    for (int w = 0; w < workers; ++w) batches.push_back(singlePathBatch(a, &task, 17000));
    // b's policy differs from a's in its last bits (the FVP's blocks): b continues from a.
    Trainer c(a);
    Trainer d(balanceArchitecture(), two, 3);
    d.loadCheckpointBytes(c.checkpointBytes(), "a");
    const IterationResult rc = c.update(batches);
    const IterationResult rd = d.update(batches);
    EXPECT_EQ(rc.behaviour_kl, rd.behaviour_kl);
    EXPECT_EQ(rc.value_loss_before, rd.value_loss_before);
    EXPECT_EQ(rc.trpo.surrogate_before, rd.trpo.surrogate_before);
    EXPECT_EQ(rc.trpo.entropy, rd.trpo.entropy);
    EXPECT_EQ(rc.trpo.gradient_norm, rd.trpo.gradient_norm);
    EXPECT_GT(rc.value_loss_before, 0.0);
  }
}

// The learner updates a copy of its trainer with the original's buffers moved in
// (takeBuffers): a cache, so the copy's updates are the original's bit for bit, whether
// it has the buffers or starts without them, and the original still updates after.
TEST_F(TrainerCheckpointTest, ACopyWithMovedBuffersUpdatesBitIdentically) {
  Trainer a(balanceArchitecture(), smallSettings(), 7);
  Balance task(8);
  a.update({singlePathBatch(a, &task, 400)});
  Trainer without(a);  // no buffers
  Trainer with(a);
  with.takeBuffers(&a);
  for (int i = 0; i < 3; ++i) {
    const std::vector<ExperienceBatch> batches = {singlePathBatch(a, &task, 400)};
    const IterationResult ra = a.update(batches);
    const IterationResult rw = with.update(batches);
    const IterationResult ro = without.update(batches);
    EXPECT_EQ(ra.trpo.surrogate_after, rw.trpo.surrogate_after);
    EXPECT_EQ(ra.trpo.surrogate_after, ro.trpo.surrogate_after);
    expectSameState(a, with);
    expectSameState(a, without);
  }
  a.saveCheckpoint(folder_ + "/a.ckpt");
  with.saveCheckpoint(folder_ + "/w.ckpt");
  EXPECT_EQ(fileBytes(folder_ + "/a.ckpt"), fileBytes(folder_ + "/w.ckpt"));
}

// The overlapped order of the learner (publish the policy, fit V while the next batch
// is sampled) gives bit-identical iterations to update() on the same batches.
TEST_F(TrainerCheckpointTest, PolicyThenValueFitEqualsUpdate) {
  Trainer a(balanceArchitecture(), smallSettings(), 7);
  Trainer b(balanceArchitecture(), smallSettings(), 7);
  Balance task1(8), task2(9);
  for (int i = 0; i < 5; ++i) {
    const std::vector<ExperienceBatch> batches = {singlePathBatch(a, &task1, 300),
                                                  singlePathBatch(a, &task2, 200)};
    const IterationResult ra = a.update(batches);
    IterationResult rb = b.updatePolicy(batches);
    EXPECT_TRUE(b.valueFitPending());
    // The policy is final before the fit: what the learner publishes.
    EXPECT_TRUE(bitEqual(a.policy().theta(), b.policy().theta()));
    EXPECT_EQ(a.policyVersion(), b.policyVersion());
    EXPECT_THROW(b.updatePolicy(batches), std::invalid_argument);
    EXPECT_THROW(b.saveCheckpoint(folder_ + "/pending.ckpt"), std::invalid_argument);
    b.fitValueFunction(&rb);
    EXPECT_FALSE(b.valueFitPending());
    EXPECT_EQ(ra.value_loss_before, rb.value_loss_before);
    EXPECT_EQ(ra.value_loss, rb.value_loss);
    EXPECT_EQ(ra.trpo.surrogate_after, rb.trpo.surrogate_after);
    expectSameState(a, b);
  }
  a.saveCheckpoint(folder_ + "/a.ckpt");
  b.saveCheckpoint(folder_ + "/b.ckpt");
  EXPECT_EQ(fileBytes(folder_ + "/a.ckpt"), fileBytes(folder_ + "/b.ckpt"));
  IterationResult none;
  EXPECT_THROW(b.fitValueFunction(&none), std::invalid_argument);
}

TEST_F(TrainerCheckpointTest, RejectsForeignOrDamagedCheckpoints) {
  Trainer a(balanceArchitecture(), smallSettings(), 7);
  Balance task(8);
  a.update({singlePathBatch(a, &task, 300)});
  const std::string path = folder_ + "/a.ckpt";
  a.saveCheckpoint(path);

  PolicyArchitecture other = balanceArchitecture();
  other.hidden_sizes = {9};
  Trainer c(other, smallSettings(), 7);
  try {
    c.loadCheckpoint(path);
    ADD_FAILURE() << "loaded a checkpoint of another architecture";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("gaussian 2 -> [8] -> 1"), std::string::npos) << e.what();
  }
  TrainerSettings other_vf = smallSettings();
  other_vf.value_function.hidden_sizes = {4, 4};
  Trainer d(balanceArchitecture(), other_vf, 7);
  EXPECT_THROW(d.loadCheckpoint(path), CheckpointError);

  std::vector<std::uint8_t> bytes = fileBytes(path);
  bytes[bytes.size() / 2] ^= 0x01;
  const std::string bad = folder_ + "/bad.ckpt";
  std::ofstream(bad, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  Trainer e(balanceArchitecture(), smallSettings(), 7);
  const Eigen::VectorXd theta = e.policy().theta();
  try {
    e.loadCheckpoint(bad);
    ADD_FAILURE() << "loaded a corrupted checkpoint";
  } catch (const CheckpointError& error) {
    EXPECT_NE(std::string(error.what()).find("checksum mismatch"), std::string::npos) << error.what();
  }
  EXPECT_TRUE(bitEqual(e.policy().theta(), theta));
  EXPECT_EQ(e.iteration(), 0u);
}

TEST(Trainer, RejectsBadBatchesAndStaysUnchanged) {
  Trainer trainer(balanceArchitecture(), smallSettings(), 1);
  Balance task(2);
  trainer.update({singlePathBatch(trainer, &task, 200)});
  const ExperienceBatch good = singlePathBatch(trainer, &task, 200);

  expectUpdateThrows(&trainer, {}, "no batches");
  ExperienceBatch b = good;
  b.policy_version = 0;
  expectUpdateThrows(&trainer, {good, b}, "batch 1: sampled by policy version 0, the current version is 1");
  b = good;
  b.paths.rewards(5) = std::nan("");
  expectUpdateThrows(&trainer, {b}, "batch 0: paths.rewards has a non-finite entry");
  b = good;
  b.paths.observations(1, 3) = INFINITY;
  expectUpdateThrows(&trainer, {b}, "paths.observations has a non-finite entry");
  b = good;
  b.paths.distributions.conservativeResize(2, 199);
  expectUpdateThrows(&trainer, {b}, "paths.distributions is 2 x 199, expected 2 x 200");
  b = good;
  b.paths.segment_ends.back() = 250;
  expectUpdateThrows(&trainer, {b}, "last segment ends at 250 but there are 200 steps");
  b = good;
  b.vine.actions_per_state = 1;
  b.vine.observations = Eigen::MatrixXd::Zero(2, 1);
  b.vine.distributions = Eigen::MatrixXd::Zero(2, 1);
  b.vine.actions = Eigen::MatrixXd::Zero(1, 1);
  b.vine.q = Eigen::VectorXd::Zero(1);
  expectUpdateThrows(&trainer, {good, b}, "mixes vine and single-path");

}

// A setting out of its range is refused when the trainer is built, naming its config key
// and value, not at the first update (FiniteButAbsurdBatchChangesNothing covers failures
// past the batch checks).
TEST(Trainer, RefusesBadSettingsAtConstructionByName) {
  const auto refusal = [](const std::function<void(TrainerSettings*)>& spoil) -> std::string {
    TrainerSettings settings = smallSettings();
    spoil(&settings);
    try {
      Trainer trainer(balanceArchitecture(), settings, 1);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(refusal([](TrainerSettings* s) { s->trpo.fvp_threads = 0; }),
            "TrainerSettings: trpo/fvp_threads must be in [1, 64], got 0");
  EXPECT_EQ(refusal([](TrainerSettings* s) { s->trpo.max_kl = -1.0; }),
            "TrainerSettings: trpo/max_kl must be > 0, got -1");
  EXPECT_EQ(refusal([](TrainerSettings* s) { s->trpo.fvp_subsample = 1.5; }),
            "TrainerSettings: trpo/fvp_subsample must be in (0, 1], got 1.5");
  EXPECT_EQ(refusal([](TrainerSettings* s) { s->trpo.backtrack_ratio = 1.0; }),
            "TrainerSettings: trpo/backtrack_ratio must be in (0, 1), got 1");
  EXPECT_EQ(refusal([](TrainerSettings* s) { s->value_function.epochs = 0; }),
            "TrainerSettings: value_function/epochs must be >= 1, got 0");
  EXPECT_EQ(refusal([](TrainerSettings* s) { s->gae_lambda = 1.5; }),
            "TrainerSettings: gae_lambda must be in [0, 1], got 1.5");
  EXPECT_EQ(refusal([](TrainerSettings* s) { s->gamma = std::nan(""); }),
            "TrainerSettings: gamma must be in [0, 1], got nan");
  EXPECT_EQ(refusal([](TrainerSettings*) {}), "accepted");
}

// Regression (issue 11): a batch of the right shape and version whose values are finite
// but absurd made the normaliser's std infinite; the version advanced with no usable
// policy and training was wedged. The update is all or nothing: it fails naming what
// became non-finite, the whole state (checkpoint bytes) is unchanged, and a good batch
// then trains as if the bad one never came.
TEST(Trainer, FiniteButAbsurdBatchChangesNothing) {
  Trainer trainer(balanceArchitecture(), smallSettings(), 1);
  Trainer reference(balanceArchitecture(), smallSettings(), 1);
  Balance task(2), reference_task(2);
  trainer.update({singlePathBatch(trainer, &task, 200)});
  reference.update({singlePathBatch(reference, &reference_task, 200)});
  const std::vector<std::uint8_t> before = trainer.checkpointBytes();
  ASSERT_EQ(before, reference.checkpointBytes());
  const ExperienceBatch good = singlePathBatch(trainer, &task, 200);
  singlePathBatch(reference, &reference_task, 200);  // same draws as `good`

  ExperienceBatch b = good;
  b.paths.observations.setConstant(1e300);
  b.paths.final_observations.setConstant(1e300);
  expectUpdateThrows(&trainer, {b}, "non-finite");
  EXPECT_EQ(trainer.checkpointBytes(), before);
  b = good;
  b.paths.rewards.setConstant(1e300);
  expectUpdateThrows(&trainer, {b}, "non-finite");
  EXPECT_EQ(trainer.checkpointBytes(), before);
  b = good;
  b.paths.actions.setConstant(1e300);
  expectUpdateThrows(&trainer, {b}, "surrogate");
  EXPECT_EQ(trainer.checkpointBytes(), before);
  b = good;
  b.paths.actions.setConstant(1e300);
  b.paths.rewards.setConstant(1e300);
  b.paths.observations.row(0).setConstant(1e300);
  expectUpdateThrows(&trainer, {b}, "non-finite");
  EXPECT_EQ(trainer.checkpointBytes(), before);

  const IterationResult next = trainer.update({good});
  EXPECT_EQ(next.iteration, 2u);
  EXPECT_EQ(next.policy_version, 2u);
  reference.update({good});
  EXPECT_EQ(trainer.checkpointBytes(), reference.checkpointBytes());
}

// --- Reward normalisation (reward_normalizer.h) ------------------------------------------

TrainerSettings rewardSettings() {
  TrainerSettings s = smallSettings();
  s.reward_normalization.enabled = true;
  return s;
}

ExperienceBatch workerBatch(const Trainer& trainer, Balance* task, int steps,
                            const std::string& worker) {
  ExperienceBatch batch = singlePathBatch(trainer, task, steps);
  batch.worker = worker;
  return batch;
}

// The trainer's GAE and value targets see exactly the normaliser's rewards: a trainer
// with the option on equals, bit for bit, one with it off fed the rewards a separate
// RewardNormalizer made of the same batches. (Balance's 30-step episodes are cut by every
// batch, so the running returns carry over from one iteration to the next.)
TEST(Trainer, RewardNormalizationFeedsTheScaledRewards) {
  Trainer on(balanceArchitecture(), rewardSettings(), 3);
  Trainer off(balanceArchitecture(), smallSettings(), 3);
  RewardNormalizer reference(rewardSettings().reward_normalization);
  Balance task1(4), task2(5);
  for (int i = 0; i < 4; ++i) {
    std::vector<ExperienceBatch> batches = {workerBatch(on, &task1, 250, "w0"),
                                            workerBatch(on, &task2, 170, "w1")};
    std::vector<Eigen::VectorXd> scaled;
    reference.normalize(batches, &scaled);
    std::vector<ExperienceBatch> scaled_batches = batches;
    for (std::size_t b = 0; b < batches.size(); ++b) {
      EXPECT_FALSE(bitEqual(scaled[b], batches[b].paths.rewards));
      scaled_batches[b].paths.rewards = scaled[b];
    }
    const IterationResult r_on = on.update(batches);
    const IterationResult r_off = off.update(scaled_batches);
    EXPECT_EQ(r_on.mean_return, r_off.mean_return);  // reported in task units, unscaled
    EXPECT_EQ(r_on.value_loss, r_off.value_loss);
    EXPECT_TRUE(bitEqual(on.policy().theta(), off.policy().theta())) << "iteration " << i;
    EXPECT_TRUE(bitEqual(on.valueFunction().theta(), off.valueFunction().theta()));
  }
  EXPECT_EQ(on.rewardNormalizer().statistics().var, reference.statistics().var);
  EXPECT_EQ(on.rewardNormalizer().returns(), reference.returns());
  EXPECT_GT(on.rewardNormalizer().statistics().count, 4 * 250.0);
}

// Off (the default) is the trainer of before: its other reward keys change nothing, the
// checkpoint keeps format version 1, and batches need no worker name.
TEST(Trainer, RewardNormalizationOffChangesNothing) {
  TrainerSettings other = smallSettings();
  other.reward_normalization.gamma = 0.5;
  other.reward_normalization.clip = 1.0;
  Trainer a(balanceArchitecture(), smallSettings(), 6);
  Trainer b(balanceArchitecture(), other, 6);
  Balance task1(7), task2(7);
  for (int i = 0; i < 3; ++i) {
    a.update({singlePathBatch(a, &task1, 200)});
    b.update({singlePathBatch(b, &task2, 200)});
  }
  const std::vector<std::uint8_t> bytes = a.checkpointBytes();
  EXPECT_EQ(bytes, b.checkpointBytes());
  ASSERT_GT(bytes.size(), 12u);
  EXPECT_EQ(bytes[8] | bytes[9] << 8 | bytes[10] << 16 | bytes[11] << 24, 1);  // version
  EXPECT_EQ(a.rewardNormalizer().statistics().count, 1e-4);  // never updated
  EXPECT_TRUE(a.rewardNormalizer().returns().empty());
}

TEST_F(TrainerCheckpointTest, RewardNormalizationResumesBitIdentical) {
  Trainer a(balanceArchitecture(), rewardSettings(), 7);
  Balance task1(8), task2(9);
  const auto batches = [&] {
    return std::vector<ExperienceBatch>{workerBatch(a, &task1, 300, "rollout_0"),
                                        workerBatch(a, &task2, 200, "rollout_1")};
  };
  for (int i = 0; i < 3; ++i) a.update(batches());
  const std::string path = folder_ + "/a.ckpt";
  a.saveCheckpoint(path);

  Trainer b(balanceArchitecture(), rewardSettings(), 12345);
  b.loadCheckpoint(path);
  expectSameState(a, b);
  const RunningMeanStd& sa = a.rewardNormalizer().statistics();
  const RunningMeanStd& sb = b.rewardNormalizer().statistics();
  EXPECT_EQ(sa.mean, sb.mean);
  EXPECT_EQ(sa.var, sb.var);
  EXPECT_EQ(sa.count, sb.count);
  EXPECT_DOUBLE_EQ(sa.count, 1e-4 + 3 * (300 + 200));  // one value per worker and step
  ASSERT_EQ(a.rewardNormalizer().returns().size(), 2u);
  EXPECT_EQ(a.rewardNormalizer().returns(), b.rewardNormalizer().returns());
  // A cut episode's running return is carried (Balance's 30-step episodes end in the
  // middle of each 300- and 200-step batch).
  EXPECT_NE(a.rewardNormalizer().returns().at("rollout_0"), 0.0);

  expectLockstepUpdates(batches, folder_, &a, &b);

  // A checkpoint with reward statistics is refused by a trainer without them, and the
  // other way round, naming the key.
  Trainer off(balanceArchitecture(), smallSettings(), 7);
  try {
    off.loadCheckpoint(path);
    ADD_FAILURE() << "a trainer without reward normalisation loaded its checkpoint";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("reward_normalization/enabled true"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(off.iteration(), 0u);
  off.update({singlePathBatch(off, &task1, 100)});
  off.saveCheckpoint(folder_ + "/c.ckpt");
  try {
    b.loadCheckpoint(folder_ + "/c.ckpt");
    ADD_FAILURE() << "loaded a checkpoint without reward statistics";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("without reward normalisation"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(b.iteration(), 6u);
}

TEST(Trainer, RewardNormalizationRefusesWhatItCannotFollow) {
  Trainer trainer(balanceArchitecture(), rewardSettings(), 1);
  Balance task(2);
  trainer.update({workerBatch(trainer, &task, 200, "w")});
  const RunningMeanStd before = trainer.rewardNormalizer().statistics();
  const std::vector<std::uint8_t> bytes = trainer.checkpointBytes();
  expectUpdateThrows(&trainer, {workerBatch(trainer, &task, 200, "")}, "names no worker");
  EXPECT_EQ(trainer.rewardNormalizer().statistics().var, before.var);
  EXPECT_EQ(trainer.checkpointBytes(), bytes);

  TrainerSettings bad = rewardSettings();
  bad.reward_normalization.clip = -1.0;
  EXPECT_EQ(trainerSettingsProblem(bad), "reward_normalization/clip must be > 0 and finite, got -1");
  EXPECT_THROW(Trainer(balanceArchitecture(), bad, 1), std::invalid_argument);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
