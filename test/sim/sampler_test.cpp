// Single-path and vine samplers: batch structure, determinism and worker streams, no
// allocation per step, common random numbers, and vine Q estimates against brute-force
// Monte Carlo on the cart-pole.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <map>
#include <memory>
#include <set>
#include <utility>
#include <vector>
#include <string>

#include "../core/numerical_checks.h"
#include "trpo_ros/sim/samplers.h"

namespace trpo_ros {
namespace {

using testing::AllocationCounter;

const std::string kModelDir = TRPO_SOURCE_DIR "/urdf";

EnvironmentSettings settingsFor(const std::string& task) {
  EnvironmentSettings settings;
  settings.task = task;
  return settings;
}

// The paper's cart-pole policy: linear Gaussian, 4 weights + 1 bias + 1 log-std.
// gains = (x, theta, x_dot, theta_dot); positive gains push towards balance.
StochasticPolicy linearCartPolePolicy(const Eigen::Vector4d& gains, double log_std) {
  PolicyArchitecture architecture;
  architecture.distribution = "gaussian";
  architecture.observation_size = 4;
  architecture.action_size = 1;
  StochasticPolicy policy(architecture, 1);
  Eigen::VectorXd theta(6);
  theta << gains, 0.0, log_std;
  EXPECT_EQ(policy.numParameters(), 6);
  policy.setTheta(theta);
  return policy;
}

StochasticPolicy mlpPolicy(const Environment& env, std::uint64_t seed) {
  PolicyArchitecture architecture;
  architecture.distribution = env.isDiscrete() ? "categorical" : "gaussian";
  architecture.observation_size = env.observationSize();
  architecture.action_size = env.isDiscrete() ? env.numActions() : env.controlSize();
  architecture.hidden_sizes = {16, 16};
  architecture.output_scale = 1.0;
  return StochasticPolicy(architecture, seed);
}

bool sameBits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

bool samePaths(const PathBatch& a, const PathBatch& b) {
  return sameBits(a.observations, b.observations) && sameBits(a.actions, b.actions) &&
         sameBits(a.rewards, b.rewards) && sameBits(a.distributions, b.distributions) &&
         a.segment_ends == b.segment_ends && a.segment_terminal == b.segment_terminal &&
         sameBits(a.final_observations, b.final_observations) &&
         a.episode_returns == b.episode_returns && a.simulator_steps == b.simulator_steps;
}

TEST(SinglePathSampler, BatchHasConsistentSegmentsFlagsAndReturns) {
  Environment env(settingsFor("cartpole"));
  StochasticPolicy policy = linearCartPolePolicy({0.1, 2.0, 0.2, 0.4}, -1.5);
  SinglePathSettings settings;
  settings.num_steps = 1700;  // > 3 episode limits: truncations, terminations and a cut
  SinglePathSampler sampler(&env, settings);
  PathBatch batch;
  // A noisy policy that balances only sometimes: some episodes fail, some are truncated.
  sampler.sample(&policy, &batch);
  const int n = settings.num_steps;
  ASSERT_EQ(batch.numSteps(), n);
  EXPECT_EQ(batch.observations.rows(), 4);
  EXPECT_EQ(batch.observations.cols(), n);
  EXPECT_EQ(batch.actions.rows(), 1);
  EXPECT_EQ(batch.distributions.rows(), 2);
  EXPECT_EQ(batch.simulator_steps, static_cast<std::uint64_t>(n));
  ASSERT_FALSE(batch.segment_ends.empty());
  EXPECT_EQ(batch.segment_ends.back(), n);
  ASSERT_EQ(batch.segment_terminal.size(), batch.segment_ends.size());
  ASSERT_EQ(batch.final_observations.cols(), static_cast<Eigen::Index>(batch.segment_ends.size()));

  const Task& task = env.task();
  int begin = 0, completed = 0, terminal = 0, truncated = 0;
  for (std::size_t s = 0; s < batch.segment_ends.size(); ++s) {
    const int end = batch.segment_ends[s];
    ASSERT_GT(end, begin);
    const int length = end - begin;
    const Eigen::VectorXd final_obs = batch.final_observations.col(static_cast<Eigen::Index>(s));
    const bool failed = std::abs(final_obs[0]) >= 2.4 || std::abs(final_obs[1]) >= 12.0 * M_PI / 180.0;
    EXPECT_EQ(static_cast<bool>(batch.segment_terminal[s]), failed) << "segment " << s;
    const bool is_last = s + 1 == batch.segment_ends.size();
    if (batch.segment_terminal[s]) {
      ++terminal;
    } else if (!is_last) {
      EXPECT_EQ(length, task.episode_limit) << "a non-terminal inner segment is a truncation";
      ++truncated;
    }
    // Episodes that ended in the batch have their return recorded: +1 per step.
    if (!is_last || batch.segment_terminal[s] || length == task.episode_limit) {
      ASSERT_LT(completed, static_cast<int>(batch.episode_returns.size()));
      EXPECT_EQ(batch.episode_returns[static_cast<std::size_t>(completed)], length);
      ++completed;
    }
    // Within a segment, each observation after the first follows from the previous step.
    begin = end;
  }
  EXPECT_EQ(completed, static_cast<int>(batch.episode_returns.size()));
  EXPECT_GT(terminal, 0);
  EXPECT_GT(truncated, 0);
  EXPECT_TRUE((batch.rewards.array() == 1.0).all());

  // The stored distributions are the policy's at the stored observations.
  Eigen::MatrixXd normalized, params;
  policy.normalizer().normalizeBatch(batch.observations, &normalized);
  policy.distributions(policy.theta(), normalized, &params);
  EXPECT_LT((params - batch.distributions).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SinglePathSampler, ObservationsChainWithinSegments) {
  // Replaying a segment's actions from its first state reproduces its observations.
  Environment env(settingsFor("hopper"));
  StochasticPolicy policy = mlpPolicy(env, 3);
  SinglePathSettings settings;
  settings.num_steps = 300;
  SinglePathSampler sampler(&env, settings);
  PathBatch batch;
  sampler.sample(&policy, &batch);
  Environment replay(settingsFor("hopper"));
  SimSnapshot state = replay.snapshot();
  const int end = batch.segment_ends.front();
  // First state: qpos[1:] and clipped qvel in the observation; x is 0 plus noise and does
  // not enter it, so set x = 0 (forward rewards use differences only).
  state.qpos[0] = 0.0;
  for (int i = 1; i < 6; ++i) state.qpos[static_cast<std::size_t>(i)] = batch.observations(i - 1, 0);
  for (int i = 0; i < 6; ++i) state.qvel[static_cast<std::size_t>(i)] = batch.observations(5 + i, 0);
  std::fill(state.qacc_warmstart.begin(), state.qacc_warmstart.end(), 0.0);
  replay.restore(state);
  double largest = 0.0;
  for (int t = 0; t < end; ++t) {
    replay.step(batch.actions.col(t));
    const Eigen::VectorXd expected =
        t + 1 < end ? Eigen::VectorXd(batch.observations.col(t + 1)) : Eigen::VectorXd(batch.final_observations.col(0));
    largest = std::max(largest, (replay.observation() - expected).cwiseAbs().maxCoeff());
  }
  // Not bit-exact (the reset's warm start and x are not in the observation), but close.
  EXPECT_LT(largest, 1e-6);
}

TEST(SinglePathSampler, DeterministicGivenSeedAndWorker) {
  const auto run = [](std::uint64_t seed, std::uint64_t worker, int batches) {
    Environment env(settingsFor("walker2d"));
    StochasticPolicy policy = mlpPolicy(env, 9);
    SinglePathSettings settings;
    settings.num_steps = 400;
    settings.seed = seed;
    settings.worker_id = worker;
    SinglePathSampler sampler(&env, settings);
    PathBatch batch;
    for (int i = 0; i < batches; ++i) sampler.sample(&policy, &batch);
    return batch;
  };
  const PathBatch a = run(4, 0, 1);
  EXPECT_TRUE(samePaths(a, run(4, 0, 1)));
  EXPECT_FALSE(samePaths(a, run(4, 1, 1))) << "workers must not share noise";
  EXPECT_FALSE(samePaths(a, run(5, 0, 1)));
  EXPECT_FALSE(samePaths(a, run(4, 0, 2))) << "the second batch continues the streams";
  EXPECT_TRUE(samePaths(run(4, 0, 2), run(4, 0, 2)));
}

// Persistent episodes: batches of 37 steps are exactly one batch of 37 x 30 steps cut
// in pieces (same states, actions, rewards; episodes go on across the cuts), and each
// episode's return is reported once, in the batch where it ends, over all its steps.
TEST(SinglePathSampler, BatchesContinueTheEpisodeInProgress) {
  const int pieces = 30, piece = 37;
  const auto sampler_run = [](int num_steps, std::uint64_t seed) {
    auto env = std::make_unique<Environment>(settingsFor("cartpole"));
    SinglePathSettings settings;
    settings.num_steps = num_steps;
    settings.seed = seed;
    return std::make_pair(std::move(env), settings);
  };
  StochasticPolicy policy = linearCartPolePolicy({0.1, 2.0, 0.2, 0.4}, -1.5);
  auto [long_env, long_settings] = sampler_run(pieces * piece, 3);
  SinglePathSampler whole(long_env.get(), long_settings);
  PathBatch all;
  whole.sample(&policy, &all);

  auto [env, settings] = sampler_run(piece, 3);
  SinglePathSampler cut(env.get(), settings);
  std::vector<double> returns;
  int since_start = 0;  // steps of the episode in progress, from the batch structure
  for (int b = 0; b < pieces; ++b) {
    if (cut.episode().in_progress) {
      EXPECT_EQ(cut.episode().steps, since_start);
    }
    PathBatch batch;
    cut.sample(&policy, &batch);
    ASSERT_EQ(batch.numSteps(), piece);
    EXPECT_TRUE(sameBits(batch.observations, all.observations.middleCols(b * piece, piece)));
    EXPECT_TRUE(sameBits(batch.actions, all.actions.middleCols(b * piece, piece)));
    EXPECT_TRUE(sameBits(batch.rewards, all.rewards.segment(b * piece, piece)));
    EXPECT_EQ(batch.segment_ends.back(), piece);
    std::size_t ended = 0;
    int begin = 0;
    for (std::size_t s = 0; s < batch.segment_ends.size(); ++s) {
      since_start += batch.segment_ends[s] - begin;
      begin = batch.segment_ends[s];
      const bool last = s + 1 == batch.segment_ends.size();
      if (!last || !cut.episode().in_progress) {
        // An episode ended here: cart-pole pays +1 per step, so its return is its length,
        // steps in earlier batches included.
        ASSERT_LT(ended, batch.episode_returns.size());
        EXPECT_EQ(batch.episode_returns[ended++], since_start);
        since_start = 0;
      }
    }
    EXPECT_EQ(ended, batch.episode_returns.size());
    returns.insert(returns.end(), batch.episode_returns.begin(), batch.episode_returns.end());
  }
  // The same episodes as the long batch; some were longer than a piece.
  EXPECT_EQ(returns, all.episode_returns);
  ASSERT_FALSE(returns.empty());
  EXPECT_GT(*std::max_element(returns.begin(), returns.end()), 4.0 * piece);

  // The old behaviour, on request: every batch starts from a reset.
  settings.continue_episodes = false;
  Environment fresh_env(settingsFor("cartpole"));
  SinglePathSampler resetting(&fresh_env, settings);
  PathBatch first, second;
  resetting.sample(&policy, &first);
  resetting.sample(&policy, &second);
  EXPECT_TRUE(sameBits(first.observations, all.observations.leftCols(piece)));
  EXPECT_FALSE(sameBits(second.observations, all.observations.middleCols(piece, piece)));
}

struct VisitSample {
  std::vector<int> indices;      ///< episode-step index of each sampled state
  std::vector<int> episode_ids;  ///< which episode (cluster) each belongs to
};

// Appends the episode-step index (steps since the episode's reset) of every state of a
// batch. *episode is the id of the episode the batch starts in; inner segments end
// episodes (the last one is cut or ends one: the next batch's start, taken from the
// sampler, tells), each new episode taking id (*next_id)++.
void appendEpisodeSteps(const PathBatch& batch, int first_index, int* episode, int* next_id,
                        VisitSample* out) {
  int index = first_index, begin = 0;
  for (std::size_t s = 0; s < batch.segment_ends.size(); ++s) {
    for (int t = begin; t < batch.segment_ends[s]; ++t) {
      out->indices.push_back(index++);
      out->episode_ids.push_back(*episode);
    }
    begin = batch.segment_ends[s];
    if (s + 1 < batch.segment_ends.size()) {
      index = 0;
      *episode = (*next_id)++;
    }
  }
}

// `workers` samplers (worker ids 0..workers-1) share each batch of batch_steps equally,
// as the learner splits it; a fixed noisy balancing policy, `iterations` batches.
VisitSample visitedSteps(int workers, int batch_steps, int iterations, bool continue_episodes) {
  StochasticPolicy policy = linearCartPolePolicy({0.1, 2.0, 0.2, 0.4}, -1.5);
  std::vector<std::unique_ptr<Environment>> envs;
  std::vector<std::unique_ptr<SinglePathSampler>> samplers;
  for (int w = 0; w < workers; ++w) {
    envs.push_back(std::make_unique<Environment>(settingsFor("cartpole")));
    SinglePathSettings settings;
    settings.num_steps = (batch_steps + workers - 1) / workers;
    settings.seed = 11;
    settings.worker_id = static_cast<std::uint64_t>(w);
    settings.continue_episodes = continue_episodes;
    samplers.push_back(std::make_unique<SinglePathSampler>(envs.back().get(), settings));
  }
  VisitSample out;
  int next_id = 0;
  std::vector<int> episode(static_cast<std::size_t>(workers));
  PathBatch batch;
  for (int i = 0; i < iterations; ++i) {
    for (int w = 0; w < workers; ++w) {
      SinglePathSampler& sampler = *samplers[static_cast<std::size_t>(w)];
      const bool continues = continue_episodes && sampler.episode().in_progress;
      if (!continues) episode[static_cast<std::size_t>(w)] = next_id++;
      const int first_index = continues ? sampler.episode().steps : 0;
      sampler.sample(&policy, &batch);
      appendEpisodeSteps(batch, first_index, &episode[static_cast<std::size_t>(w)], &next_id, &out);
    }
  }
  return out;
}

// Fraction of states with index >= threshold, and its variance with episodes as the
// independent units (a ratio estimator: states within an episode are correlated,
// episodes are independent given the fixed policy and independent reset noise).
std::pair<double, double> fractionAtLeast(const VisitSample& v, int threshold) {
  std::map<int, std::pair<double, double>> clusters;  // id -> (states, states >= threshold)
  for (std::size_t j = 0; j < v.indices.size(); ++j) {
    auto& c = clusters[v.episode_ids[j]];
    c.first += 1.0;
    c.second += v.indices[j] >= threshold ? 1.0 : 0.0;
  }
  const double n = static_cast<double>(v.indices.size());
  double hits = 0.0;
  for (const auto& [id, c] : clusters) hits += c.second;
  const double p = hits / n;
  double variance = 0.0;
  for (const auto& [id, c] : clusters) variance += (c.second - p * c.first) * (c.second - p * c.first);
  return {p, variance / (n * n)};
}

// Largest |z| over thresholds of the difference in state-visit fractions.
double largestVisitZ(const VisitSample& a, const VisitSample& b, const std::vector<int>& thresholds) {
  double largest = 0.0;
  for (int threshold : thresholds) {
    const auto [pa, va] = fractionAtLeast(a, threshold);
    const auto [pb, vb] = fractionAtLeast(b, threshold);
    largest = std::max(largest, std::abs(pa - pb) / std::sqrt(va + vb + 1e-300));
  }
  return largest;
}

// The state-visit distribution (episode-step index of the sampled states) with 8 workers
// sharing a 2048-step batch equals that of 1 worker sampling all 2048 steps. Episodes of
// the cart-pole's noisy balancer run up to its 500-step limit, longer than a worker's
// 256-step share. Tolerance: the fractions of states at index >= 50, 100, ..., 450 agree
// within 4 standard errors (episode-clustered, both samples' variances added); for a
// correct sampler each threshold exceeds that with probability about 6e-5. The same test
// on samplers that reset at every batch (the behaviour before) fails by far.
TEST(SinglePathSampler, StateVisitsDoNotDependOnTheNumberOfWorkers) {
  const int batch = 2048, iterations = 30;
  const std::vector<int> thresholds = {50, 100, 150, 200, 250, 300, 350, 400, 450};
  const VisitSample one = visitedSteps(1, batch, iterations, true);
  const VisitSample eight = visitedSteps(8, batch, iterations, true);
  ASSERT_EQ(one.indices.size(), eight.indices.size());
  const auto [late_one, late_variance] = fractionAtLeast(one, 300);
  EXPECT_GT(late_one, 0.1) << "the policy must reach states beyond a worker's share";
  EXPECT_GT(late_one, 8.0 * std::sqrt(late_variance));
  const double z = largestVisitZ(one, eight, thresholds);
  EXPECT_LT(z, 4.0);

  const VisitSample eight_resetting = visitedSteps(8, batch, iterations, false);
  const double z_resetting = largestVisitZ(one, eight_resetting, thresholds);
  std::printf("largest |z| of the visit fractions, 8 vs 1 workers: %.2f (resetting every batch: %.1f); "
              "1 worker: %.3f of states at index >= 300\n",
              z, z_resetting, late_one);
  EXPECT_EQ(*std::max_element(eight_resetting.indices.begin(), eight_resetting.indices.end()),
            batch / 8 - 1);
  EXPECT_GT(z_resetting, 8.0);
}

TEST(SinglePathSampler, RejectsAPolicyOfAnotherTask) {
  Environment env(settingsFor("cartpole"));
  Environment hopper(settingsFor("hopper"));
  StochasticPolicy policy = mlpPolicy(hopper, 1);
  SinglePathSampler sampler(&env, SinglePathSettings{});
  PathBatch batch;
  EXPECT_THROW(sampler.sample(&policy, &batch), std::invalid_argument);
  StochasticPolicy categorical = mlpPolicy(Environment(settingsFor("cartpole_discrete")), 1);
  EXPECT_THROW(sampler.sample(&categorical, &batch), std::invalid_argument);
}

TEST(SinglePathSampler, DiscreteTaskStoresActionIndices) {
  Environment env(settingsFor("cartpole_discrete"));
  StochasticPolicy policy = mlpPolicy(env, 2);
  SinglePathSettings settings;
  settings.num_steps = 300;
  SinglePathSampler sampler(&env, settings);
  PathBatch batch;
  sampler.sample(&policy, &batch);
  EXPECT_EQ(batch.distributions.rows(), 2);
  int left = 0;
  for (int t = 0; t < batch.numSteps(); ++t) {
    ASSERT_TRUE(batch.actions(0, t) == 0.0 || batch.actions(0, t) == 1.0);
    left += batch.actions(0, t) == 0.0;
  }
  EXPECT_GT(left, 0);
  EXPECT_LT(left, batch.numSteps());
}

// The number of heap allocations of a batch does not grow with its length: the step
// loops (policy, MuJoCo, task, bookkeeping) allocate nothing.
TEST(Samplers, AllocationsDoNotGrowWithSteps) {
  Environment env(settingsFor("hopper"));
  StochasticPolicy policy = mlpPolicy(env, 1);
  const auto single_path_allocations = [&](int steps) {
    SinglePathSettings settings;
    settings.num_steps = steps;
    SinglePathSampler sampler(&env, settings);
    PathBatch batch;
    sampler.sample(&policy, &batch);  // sizes the batch
    AllocationCounter counter;
    sampler.sample(&policy, &batch);
    return counter.count();
  };
  const long short_batch = single_path_allocations(100);
  const long long_batch = single_path_allocations(3000);
  EXPECT_EQ(long_batch, short_batch);
  EXPECT_LE(long_batch, 4);

  const auto vine_allocations = [&](int trunk_length, int rollout_length) {
    VineSettings settings;
    settings.num_trunks = 2;
    settings.trunk_length = trunk_length;
    settings.q_values_per_batch = 40;
    settings.actions_per_state = 4;
    settings.rollout_length = rollout_length;
    VineSampler sampler(&env, settings);
    ExperienceBatch batch;
    sampler.sample(&policy, &batch);
    AllocationCounter counter;
    sampler.sample(&policy, &batch);
    return counter.count();
  };
  const long small_vine = vine_allocations(100, 10);
  const long large_vine = vine_allocations(1000, 100);
  EXPECT_EQ(large_vine, small_vine);
  EXPECT_LE(large_vine, 4);
}

TEST(VineSampler, CommonRandomNumbersGiveIdenticalQForIdenticalActions) {
  Environment env(settingsFor("hopper"));
  StochasticPolicy policy = mlpPolicy(env, 5);  // log-std 0: noise matters
  for (int i = 0; i < 20; ++i) env.step(Eigen::Vector3d(0.2, -0.1, 0.3));
  const SimSnapshot state = env.snapshot();
  VineSampler vine(&env, VineSettings{});
  Eigen::MatrixXd actions(3, 3);
  actions.col(0) << 0.5, -0.5, 0.2;
  actions.col(1) = actions.col(0);
  actions.col(2) << -0.5, 0.5, -0.2;
  Eigen::VectorXd q;
  vine.evaluateActions(state, actions, 77, 100, &policy, &q);
  ASSERT_EQ(q.size(), 3);
  EXPECT_EQ(std::memcmp(&q[0], &q[1], sizeof(double)), 0) << q.transpose();
  EXPECT_NE(q[0], q[2]);
  // The identity comes from sharing the noise: other noise gives another return.
  Eigen::VectorXd other;
  vine.evaluateActions(state, actions.leftCols(1), 78, 100, &policy, &other);
  EXPECT_NE(other[0], q[0]);
  // And it is reproducible.
  Eigen::VectorXd again;
  vine.evaluateActions(state, actions, 77, 100, &policy, &again);
  EXPECT_TRUE(sameBits(q, again));
}

// Vine Q estimates against brute-force Monte Carlo written independently here (its own
// noise generator, its own rollout loop): from a cart-pole state near failure, for two
// actions, the mean of M vine estimates (different common-random-number seeds) and of N
// brute-force rollouts agree within 4 combined standard errors.
TEST(VineSampler, QEstimatesAgreeWithBruteForceMonteCarloOnCartPole) {
  Environment env(settingsFor("cartpole"));
  StochasticPolicy policy = linearCartPolePolicy({0.05, 1.0, 0.1, 0.2}, -1.0);
  SimSnapshot state = env.snapshot();
  state.qpos = {0.3, 0.12};
  state.qvel = {0.2, 0.6};
  const double gamma = 0.99;
  const int horizon = 100;
  VineSettings settings;
  settings.gamma = gamma;
  VineSampler vine(&env, settings);

  const auto meanAndVariance = [](const std::vector<double>& x) {
    double mean = 0.0, square = 0.0;
    for (const double v : x) mean += v;
    mean /= static_cast<double>(x.size());
    for (const double v : x) square += (v - mean) * (v - mean);
    return std::make_pair(mean, square / static_cast<double>(x.size() - 1));
  };
  std::mt19937_64 engine(2024);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double sigma = std::exp(-1.0);

  std::vector<double> means;
  for (const double first_action : {1.0, -1.0}) {
    SCOPED_TRACE("action " + std::to_string(first_action));
    const Eigen::MatrixXd action = Eigen::MatrixXd::Constant(1, 1, first_action);
    std::vector<double> vine_q, brute_q;
    for (int m = 0; m < 400; ++m) {
      Eigen::VectorXd q;
      vine.evaluateActions(state, action, 1000 + static_cast<std::uint64_t>(m), horizon, &policy, &q);
      vine_q.push_back(q[0]);
    }
    Eigen::VectorXd mean_action(1);
    for (int n = 0; n < 2000; ++n) {
      env.restore(state);
      StepResult result = env.step(action.col(0));
      double q = result.reward, discount = 1.0;
      for (int t = 1; t < horizon && !result.terminated; ++t) {
        policy.meanAction(env.observation(), mean_action);
        mean_action[0] += sigma * normal(engine);
        result = env.step(mean_action);
        discount *= gamma;
        q += discount * result.reward;
      }
      brute_q.push_back(q);
    }
    const auto [vine_mean, vine_variance] = meanAndVariance(vine_q);
    const auto [brute_mean, brute_variance] = meanAndVariance(brute_q);
    const double tolerance = 4.0 * std::sqrt(vine_variance / 400.0 + brute_variance / 2000.0);
    EXPECT_GT(brute_variance, 0.0) << "the noise must matter for this check to mean anything";
    EXPECT_NEAR(vine_mean, brute_mean, tolerance);
    std::cout << "Q(s, " << first_action << "): vine " << vine_mean << ", brute force " << brute_mean
              << ", tolerance " << tolerance << "\n";
    means.push_back(brute_mean);
  }
  // Pushing towards the lean (+1) recovers better than pushing away (-1).
  EXPECT_GT(means[0], means[1]);
}

TEST(VineSampler, BatchStructure) {
  Environment env(settingsFor("cartpole"));
  StochasticPolicy policy = linearCartPolePolicy({0.05, 1.0, 0.1, 0.2}, -0.5);
  VineSettings settings;
  settings.num_trunks = 3;
  settings.trunk_length = 200;
  settings.q_values_per_batch = 60;
  settings.actions_per_state = 4;
  settings.rollout_length = 30;
  VineSampler vine(&env, settings);
  ASSERT_EQ(vine.numStates(), 15);
  ExperienceBatch batch;
  batch.policy_version = 7;
  vine.sample(&policy, &batch);
  EXPECT_EQ(batch.policy_version, 7u);
  const VineBatch& v = batch.vine;
  const PathBatch& paths = batch.paths;
  EXPECT_EQ(paths.numSteps(), 600);
  EXPECT_EQ(v.actions_per_state, 4);
  EXPECT_EQ(v.numStates(), 15);
  EXPECT_EQ(v.observations.rows(), 4);
  EXPECT_EQ(v.actions.rows(), 1);
  EXPECT_EQ(v.actions.cols(), 60);
  EXPECT_EQ(v.distributions.cols(), 15);
  EXPECT_EQ(v.q.size(), 60);
  // Every trunk ends a segment (cut, or an episode end).
  for (int trunk = 1; trunk <= 3; ++trunk) {
    EXPECT_NE(std::find(paths.segment_ends.begin(), paths.segment_ends.end(), trunk * 200),
              paths.segment_ends.end());
  }
  // Every rollout-set state is a distinct trunk state, with the trunk's distribution.
  std::set<int> columns;
  for (int n = 0; n < v.numStates(); ++n) {
    int found = -1;
    for (int t = 0; t < paths.numSteps() && found < 0; ++t) {
      if (paths.observations.col(t) == v.observations.col(n)) found = t;
    }
    ASSERT_GE(found, 0) << "state " << n;
    columns.insert(found);
    EXPECT_EQ(v.distributions.col(n), paths.distributions.col(found));
  }
  EXPECT_EQ(columns.size(), 15u);
  // Cart-pole: +1 per step, so each Q lies in [1, sum_{t<30} 0.99^t].
  const double most = (1.0 - std::pow(0.99, 30)) / (1.0 - 0.99);
  EXPECT_GE(v.q.minCoeff(), 1.0);
  EXPECT_LE(v.q.maxCoeff(), most + 1e-9);
  EXPECT_GT(paths.simulator_steps, 600u);
  EXPECT_LE(paths.simulator_steps, 600u + 60u * 30u);
}

// Trunks continue the episode where the previous trunk stopped, also across batches
// (the branches in between do not disturb it).
TEST(VineSampler, TrunksContinueTheEpisodeInProgress) {
  Environment env(settingsFor("cartpole"));
  StochasticPolicy policy = linearCartPolePolicy({0.1, 2.0, 0.2, 0.4}, -1.5);
  VineSettings settings;
  settings.num_trunks = 2;
  settings.trunk_length = 60;
  settings.q_values_per_batch = 40;
  settings.actions_per_state = 4;
  settings.rollout_length = 30;
  VineSampler vine(&env, settings);
  ExperienceBatch batch;
  int across_batches = 0, across_trunks = 0, trunk_cuts = 0;
  for (int b = 0; b < 20; ++b) {
    const bool in_progress = vine.episode().in_progress;
    const Eigen::VectorXd last_final =
        b > 0 ? Eigen::VectorXd(batch.paths.final_observations.rightCols(1)) : Eigen::VectorXd();
    vine.sample(&policy, &batch);
    const PathBatch& p = batch.paths;
    if (in_progress) {
      EXPECT_TRUE(sameBits(p.observations.col(0), last_final)) << "batch " << b;
      ++across_batches;
    }
    // A non-terminal segment ending at the first trunk's end is a cut (or, rarely, the
    // episode limit): the second trunk starts where it stopped.
    for (std::size_t s = 0; s + 1 < p.segment_ends.size(); ++s) {
      if (p.segment_ends[s] != settings.trunk_length || p.segment_terminal[s]) continue;
      ++trunk_cuts;
      across_trunks += sameBits(p.observations.col(settings.trunk_length),
                                p.final_observations.col(static_cast<Eigen::Index>(s)));
    }
  }
  EXPECT_GT(across_batches, 10);
  EXPECT_GT(trunk_cuts, 10);
  EXPECT_EQ(across_trunks, trunk_cuts);
  settings.trunk_length = 50;
  vine.setBatchSettings(settings);
  EXPECT_EQ(vine.settings().trunk_length, 50);
  settings.rollout_length = 0;
  EXPECT_THROW(vine.setBatchSettings(settings), std::invalid_argument);
  EXPECT_EQ(vine.settings().rollout_length, 30);
}

TEST(VineSampler, DiscreteTasksTryEveryActionOnce) {
  Environment env(settingsFor("cartpole_discrete"));
  StochasticPolicy policy = mlpPolicy(env, 4);
  VineSettings settings;
  settings.num_trunks = 2;
  settings.trunk_length = 100;
  settings.q_values_per_batch = 20;
  settings.actions_per_state = 2;
  settings.rollout_length = 20;
  VineSampler vine(&env, settings);
  ExperienceBatch batch;
  vine.sample(&policy, &batch);
  ASSERT_EQ(batch.vine.numStates(), 10);
  for (int n = 0; n < 10; ++n) {
    EXPECT_EQ(batch.vine.actions(0, 2 * n), 0.0);
    EXPECT_EQ(batch.vine.actions(0, 2 * n + 1), 1.0);
  }
  settings.actions_per_state = 3;
  EXPECT_THROW(VineSampler(&env, settings), std::invalid_argument);
}

TEST(VineSampler, DeterministicGivenSeedAndWorker) {
  const auto run = [](std::uint64_t worker) {
    Environment env(settingsFor("hopper"));
    StochasticPolicy policy = mlpPolicy(env, 6);
    VineSettings settings;
    settings.num_trunks = 2;
    settings.trunk_length = 150;
    settings.q_values_per_batch = 24;
    settings.rollout_length = 25;
    settings.seed = 8;
    settings.worker_id = worker;
    VineSampler vine(&env, settings);
    ExperienceBatch batch;
    vine.sample(&policy, &batch);
    return batch;
  };
  const ExperienceBatch a = run(0), b = run(0), c = run(1);
  EXPECT_TRUE(samePaths(a.paths, b.paths));
  EXPECT_TRUE(sameBits(a.vine.q, b.vine.q));
  EXPECT_TRUE(sameBits(a.vine.actions, b.vine.actions));
  EXPECT_FALSE(samePaths(a.paths, c.paths));
  EXPECT_FALSE(sameBits(a.vine.q, c.vine.q));
}

TEST(VineSampler, RolloutFromStateIsReproducibleFromItsSeed) {
  Environment env(settingsFor("walker2d"));
  StochasticPolicy policy = mlpPolicy(env, 2);
  for (int i = 0; i < 10; ++i) env.step(Eigen::VectorXd::Constant(6, 0.1));
  const SimSnapshot state = env.snapshot();
  VineSampler vine(&env, VineSettings{});
  Eigen::MatrixXd actions, again_actions, other_actions;
  Eigen::VectorXd q, again_q, other_q;
  const std::uint64_t steps = vine.rolloutFromState(state, 4, 50, 123, &policy, &actions, &q);
  EXPECT_GE(steps, 4u);
  EXPECT_LE(steps, 200u);
  ASSERT_EQ(actions.rows(), 6);
  ASSERT_EQ(actions.cols(), 4);
  ASSERT_EQ(q.size(), 4);
  // Steps in between do not matter: the answer depends on the state and the seed only.
  for (int i = 0; i < 30; ++i) env.step(Eigen::VectorXd::Constant(6, -0.2));
  vine.rolloutFromState(state, 4, 50, 123, &policy, &again_actions, &again_q);
  EXPECT_TRUE(sameBits(actions, again_actions));
  EXPECT_TRUE(sameBits(q, again_q));
  vine.rolloutFromState(state, 4, 50, 124, &policy, &other_actions, &other_q);
  EXPECT_FALSE(sameBits(actions, other_actions));
  // Distinct actions, shared noise: the Q values differ by the actions only.
  EXPECT_NE(q[0], q[1]);
}

TEST(VineSampler, RejectsImpossibleSettings) {
  Environment env(settingsFor("cartpole"));
  VineSettings settings;
  settings.num_trunks = 1;
  settings.trunk_length = 10;
  settings.q_values_per_batch = 400;  // 100 states from 10 trunk states
  EXPECT_THROW(VineSampler(&env, settings), std::invalid_argument);
  settings = VineSettings{};
  settings.gamma = 1.5;
  EXPECT_THROW(VineSampler(&env, settings), std::invalid_argument);
  settings = VineSettings{};
  settings.rollout_length = 0;
  EXPECT_THROW(VineSampler(&env, settings), std::invalid_argument);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
