// The in-process experiment runner (sim/experiment.h) that `./trpo paper` drives.
#include "trpo_ros/sim/experiment.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace trpo_ros {
namespace {

// Cart-pole with config/cartpole.yaml's policy and batch (linear, 4000 steps).
ExperimentSettings cartpole(const std::string& algorithm, int iterations) {
  ExperimentSettings s;
  s.task = "cartpole";
  s.algorithm = algorithm;
  s.seed = 3;
  s.iterations = iterations;
  setExperimentParameter("policy/hidden_sizes", "[]", &s);
  setExperimentParameter("batch_steps", "4000", &s);
  setExperimentParameter("vine/trunks", "8", &s);
  setExperimentParameter("vine/trunk_length", "500", &s);
  setExperimentParameter("vine/q_values", "800", &s);
  setExperimentParameter("vine/rollout_length", "50", &s);
  return s;
}

int fields(const std::string& line) {
  std::istringstream in(line);
  std::string field;
  int n = 0;
  while (std::getline(in, field, ',')) ++n;
  return n;
}

TEST(Experiment, ParametersUseTheLearnersNames) {
  ExperimentSettings s;
  setExperimentParameter("trpo/max_kl", "0.02", &s);
  setExperimentParameter("policy/hidden_sizes", "[30]", &s);
  setExperimentParameter("value_function/hidden_sizes", "[64, 32]", &s);
  setExperimentParameter("normalize_observations", "false", &s);
  setExperimentParameter("timeout", "60.0", &s);  // transport key: accepted, unused
  EXPECT_DOUBLE_EQ(s.trainer.trpo.max_kl, 0.02);
  EXPECT_EQ(s.policy.hidden_sizes, std::vector<int>({30}));
  EXPECT_EQ(s.trainer.value_function.hidden_sizes, std::vector<int>({64, 32}));
  EXPECT_FALSE(s.trainer.normalize_observations);
  setExperimentParameter("policy/hidden_sizes", "[]", &s);
  EXPECT_TRUE(s.policy.hidden_sizes.empty());
  EXPECT_THROW(setExperimentParameter("trpo/maxkl", "0.01", &s), std::invalid_argument);
  EXPECT_THROW(setExperimentParameter("batch_steps", "12.5", &s), std::invalid_argument);
  EXPECT_THROW(setExperimentParameter("gamma", "nan", &s), std::invalid_argument);
  EXPECT_THROW(setExperimentParameter("policy/hidden_sizes", "30", &s), std::invalid_argument);
}

std::string errorOf(const std::string& key, const std::string& value) {
  ExperimentSettings s;
  try {
    setExperimentParameter(key, value, &s);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(Experiment, ParameterErrorsNameTheKey) {
  EXPECT_EQ(errorOf("trpo/maxkl", "0.01"),
            "unknown parameter 'trpo/maxkl' (the learner's names, e.g. trpo/max_kl, "
            "vine/trunks, or cem/..., cma_es/..., continue_episodes, workers)");
  EXPECT_EQ(errorOf("gamma", "nan"), "parameter gamma: 'nan' is not a finite number");
  EXPECT_EQ(errorOf("vine/trunks", "2.5"), "parameter vine/trunks: '2.5' is not an integer");
  EXPECT_EQ(errorOf("standardize_advantages", "1"),
            "parameter standardize_advantages: '1' is not true or false");
  EXPECT_EQ(errorOf("value_function/hidden_sizes", "64"),
            "parameter value_function/hidden_sizes: '64' is not a list like [64, 64]");
}

TEST(Experiment, AlgorithmDecidesTheStepRuleAndRunKeysAreIgnored) {
  ExperimentSettings s;
  const ExperimentSettings defaults;
  setExperimentParameter("trpo/step_rule", "natural_gradient", &s);
  EXPECT_EQ(s.trainer.trpo.step_rule, StepRule::kTrpo);
  for (const char* key : {"seed", "task", "mode", "max_request_steps"}) {
    setExperimentParameter(key, "7", &s);
  }
  EXPECT_EQ(s.seed, defaults.seed);
  EXPECT_EQ(s.task, defaults.task);
  setExperimentParameter("cem/population", "40", &s);
  setExperimentParameter("cma_es/initial_sigma", "0.25", &s);
  setExperimentParameter("vine/actions_per_state", "2", &s);
  EXPECT_EQ(s.cem.population, 40);
  EXPECT_EQ(s.cma_es.initial_sigma, 0.25);
  EXPECT_EQ(s.vine.actions_per_state, 2);
  EXPECT_EQ(s.vine.rollout_length, defaults.vine.rollout_length);
}

TEST(Experiment, UnknownAlgorithmIsRejected) {
  ExperimentSettings s = cartpole("reinforce", 1);
  EXPECT_THROW(Experiment experiment(s), std::invalid_argument);
}

TEST(Experiment, CartpoleSinglePathImproves) {
  Experiment experiment(cartpole("single_path", 8));
  EXPECT_EQ(experiment.numParameters(), 6);  // the paper's linear policy: 4 + 1 + log-std
  std::vector<ExperimentRow> rows;
  while (!experiment.done()) rows.push_back(experiment.step());
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows.back().result.env_steps, 8u * 4000u);
  EXPECT_EQ(experiment.envSteps(), 8u * 4000u);
  // Measured with seed 3: about 20 at the start, the 500-step limit within 8 iterations.
  EXPECT_LT(rows.front().result.mean_return, 100.0);
  EXPECT_GT(rows.back().result.mean_return, 3.0 * rows.front().result.mean_return);
  EXPECT_GT(rows.back().eval_return, 200.0);
  EXPECT_EQ(fields(experimentProgressHeader()), 21);
  EXPECT_EQ(fields(experimentProgressLine(rows.back())), 21);
}

// --save-policy: the trained policy as a policy file that policy_node can deploy, with
// the task's joints, control range and recipe, and the trained parameters and normaliser.
TEST(Experiment, PolicyFileDeploysTheTrainedPolicy) {
  Experiment experiment(cartpole("single_path", 2));
  ExperimentRow last;
  while (!experiment.done()) last = experiment.step();
  const PolicyFileContents file = decodePolicyFile(encodePolicyFile(experiment.policyFile()), "test");
  EXPECT_EQ(file.task, "cartpole");
  EXPECT_EQ(file.joint_names, (std::vector<std::string>{"cart_joint", "pole_joint"}));
  EXPECT_EQ(file.policy_version, 2u);
  EXPECT_EQ(file.recipe.actuator_names, std::vector<std::string>{"cart_force"});
  ASSERT_EQ(file.recipe.actuator_gear.size(), 1);
  EXPECT_EQ(file.recipe.actuator_gear(0), 10.0);
  EXPECT_DOUBLE_EQ(file.recipe.control_period, 0.02);
  EXPECT_FALSE(file.recipe.task_definition.empty());
  ASSERT_EQ(file.action_low.size(), 1);
  EXPECT_EQ(file.action_low(0), -1.0);
  EXPECT_EQ(file.action_high(0), 1.0);
  // The trained parameters: the experiment's evaluation (the same start states every
  // time) of the file's theta gives the last iteration's evaluation return.
  const StochasticPolicy deployed = makePolicy(file);
  EXPECT_EQ(experiment.evaluate(deployed.theta()), last.eval_return);
  EXPECT_EQ(deployed.normalizer().count(), 2.0 * 4000.0);  // the trained normaliser

  Experiment search(cartpole("cem", 1));
  EXPECT_THROW(search.policyFile(), std::invalid_argument);
}

// workers: the iteration's batch from that many samplers, each of ceil(batch_steps /
// workers) steps with noise of its own, as the graph's rollout nodes; 1 is one sampler.
TEST(Experiment, WorkersSampleTheBatchInShares) {
  ExperimentSettings one = cartpole("single_path", 2);
  ExperimentSettings two = one;
  setExperimentParameter("workers", "2", &two);
  EXPECT_EQ(two.workers, 2);
  Experiment a(one), b(two), b_again(two);
  const ExperimentRow a1 = a.step(), b1 = b.step(), b1_again = b_again.step();
  EXPECT_EQ(b1.result.env_steps, 4000u);  // 2 x 2000
  EXPECT_EQ(b1.result.batch_env_steps, 4000u);
  EXPECT_NE(b1.result.mean_return, a1.result.mean_return);  // another sampler's noise
  EXPECT_EQ(b1.result.mean_return, b1_again.result.mean_return);  // repeatable
  EXPECT_EQ(b1.result.trpo.surrogate_after, b1_again.result.trpo.surrogate_after);

  ExperimentSettings odd = one;
  setExperimentParameter("workers", "3", &odd);
  EXPECT_EQ(Experiment(odd).step().result.env_steps, 3u * 1334u);  // ceil(4000 / 3) each
  ExperimentSettings vine = cartpole("vine", 1);
  setExperimentParameter("workers", "2", &vine);
  EXPECT_THROW(Experiment{vine}, std::invalid_argument);
  setExperimentParameter("workers", "0", &one);
  EXPECT_THROW(Experiment{one}, std::invalid_argument);
}

// continue_episodes reaches the sampler: the first batches are the same (both start from
// a reset), the second differ (one continues the episode the first batch cut, the other
// resets). 4000 steps end the first batch inside an episode.
TEST(Experiment, ContinueEpisodesFalseStartsEveryBatchFromAReset) {
  ExperimentSettings persistent = cartpole("single_path", 2);
  ExperimentSettings reset = persistent;
  setExperimentParameter("continue_episodes", "false", &reset);
  EXPECT_TRUE(persistent.continue_episodes);
  EXPECT_FALSE(reset.continue_episodes);
  Experiment a(persistent), b(reset);
  const ExperimentRow a1 = a.step(), b1 = b.step();
  EXPECT_EQ(a1.result.episodes, b1.result.episodes);
  EXPECT_EQ(a1.result.mean_return, b1.result.mean_return);
  const ExperimentRow a2 = a.step(), b2 = b.step();
  EXPECT_NE(a2.result.mean_return, b2.result.mean_return);
}

// reward_normalization/... reach the trainer: on, the same batches train another policy
// (the rewards it fits are scaled) with the same reported returns of the first iteration;
// what it cannot follow (vine, batches that reset, a bad clip) is refused at start, by name.
TEST(Experiment, RewardNormalizationIsAnOptionRefusedWhereItCannotWork) {
  ExperimentSettings off = cartpole("single_path", 2);
  setExperimentParameter("workers", "2", &off);
  ExperimentSettings on = off;
  setExperimentParameter("reward_normalization/enabled", "true", &on);
  setExperimentParameter("reward_normalization/gamma", "0.95", &on);
  setExperimentParameter("reward_normalization/clip", "5", &on);
  EXPECT_TRUE(on.trainer.reward_normalization.enabled);
  EXPECT_EQ(on.trainer.reward_normalization.gamma, 0.95);
  EXPECT_EQ(on.trainer.reward_normalization.clip, 5.0);
  Experiment a(off), b(on);
  const ExperimentRow a1 = a.step(), b1 = b.step();
  EXPECT_EQ(a1.result.mean_return, b1.result.mean_return);  // same data, task units
  EXPECT_NE(a1.result.trpo.surrogate_after, b1.result.trpo.surrogate_after);
  EXPECT_GT(b1.result.mean_return, 1.0);

  const auto startError = [](const ExperimentSettings& s) -> std::string {
    try {
      Experiment experiment(s);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  ExperimentSettings vine = cartpole("vine", 1);
  setExperimentParameter("reward_normalization/enabled", "true", &vine);
  EXPECT_NE(startError(vine).find("reward_normalization/enabled true needs single-path"),
            std::string::npos);
  ExperimentSettings reset = on;
  setExperimentParameter("continue_episodes", "false", &reset);
  EXPECT_NE(startError(reset).find("continue_episodes false"), std::string::npos);
  ExperimentSettings bad_clip = on;
  setExperimentParameter("reward_normalization/clip", "0", &bad_clip);
  EXPECT_NE(startError(bad_clip).find("reward_normalization/clip must be > 0"), std::string::npos)
      << startError(bad_clip);
}

TEST(Experiment, VineCountsItsBranchSteps) {
  Experiment experiment(cartpole("vine", 1));
  const ExperimentRow row = experiment.step();
  EXPECT_TRUE(experiment.done());
  // 8 x 500 trunk steps plus 800 branches of 1..50 steps each.
  EXPECT_GE(row.result.env_steps, 8u * 500u + 800u);
  EXPECT_LE(row.result.env_steps, 8u * 500u + 800u * 50u);
  EXPECT_EQ(row.result.env_steps, experiment.envSteps());
}

TEST(Experiment, StepBudgetStopsAtTheFirstIterationPastIt) {
  ExperimentSettings s = cartpole("natural_gradient", 0);
  s.total_steps = 10000;
  Experiment experiment(s);
  int iterations = 0;
  while (!experiment.done()) {
    experiment.step();
    ++iterations;
  }
  EXPECT_EQ(iterations, 3);  // 3 x 4000 >= 10000 > 2 x 4000
}

// Skipping evaluations must not change training: the evaluation has its own environment
// and draws no random numbers.
TEST(Experiment, EvalEveryEvaluatesOnScheduleAndAtTheEnd) {
  Experiment every_iteration(cartpole("single_path", 5));
  ExperimentSettings s = cartpole("single_path", 5);
  s.eval_every = 3;
  Experiment sparse(s);
  for (int i = 1; i <= 5; ++i) {
    const ExperimentRow dense_row = every_iteration.step();
    const ExperimentRow sparse_row = sparse.step();
    EXPECT_EQ(sparse_row.result.mean_return, dense_row.result.mean_return) << "iteration " << i;
    if (i == 3 || i == 5) {
      EXPECT_EQ(sparse_row.eval_return, dense_row.eval_return) << "iteration " << i;
    } else {
      EXPECT_TRUE(std::isnan(sparse_row.eval_return)) << "iteration " << i;
    }
  }
  s.eval_every = 0;
  EXPECT_THROW(Experiment bad(s), std::invalid_argument);
}

// Cart-pole pays +1 per step, so a generation's steps are its population times its mean
// score: the candidate episodes, and only they, are counted.
void expectCandidateEpisodesCounted(const std::string& algorithm, const std::string& key,
                                    int population) {
  ExperimentSettings s = cartpole(algorithm, 2);
  setExperimentParameter(key, std::to_string(population), &s);
  Experiment experiment(s);
  EXPECT_EQ(experiment.numParameters(), 5);  // 4 weights + bias; the log-std is not searched
  std::uint64_t steps = 0;
  while (!experiment.done()) {
    const ExperimentRow row = experiment.step();
    EXPECT_EQ(row.result.episodes, population);
    EXPECT_DOUBLE_EQ(static_cast<double>(row.result.batch_env_steps),
                     population * row.result.mean_return);
    steps += row.result.batch_env_steps;
    EXPECT_EQ(row.result.env_steps, steps);
    EXPECT_GE(row.eval_return, 1.0);
    EXPECT_LE(row.eval_return, 500.0);
  }
  EXPECT_EQ(experiment.iteration(), 2u);
  EXPECT_GE(steps, 2u * static_cast<std::uint64_t>(population));
}

TEST(Experiment, CemCountsItsCandidateEpisodes) {
  expectCandidateEpisodesCounted("cem", "cem/population", 12);
}

TEST(Experiment, CmaEsCountsItsCandidateEpisodes) {
  expectCandidateEpisodesCounted("cma_es", "cma_es/population", 8);
}

TEST(Experiment, CemFindsABalancingLinearPolicy) {
  ExperimentSettings s = cartpole("cem", 10);
  setExperimentParameter("cem/population", "30", &s);
  Experiment experiment(s);
  ExperimentRow first = experiment.step();
  ExperimentRow last = first;
  while (!experiment.done()) last = experiment.step();
  // Measured with seed 3: the search mean's return goes from about 60 to over 300.
  EXPECT_GT(last.eval_return, 3.0 * first.eval_return);
  EXPECT_GT(last.eval_return, 250.0);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
