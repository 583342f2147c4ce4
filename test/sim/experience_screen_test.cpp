// Screening of received experience (experience_screen.h) with the bounds of each task
// (experience_bounds.h): genuine batches of every task, single path and vine, pass; a
// value beyond what the task can produce, distributions that are not the policy's, and
// actions far from their distribution are rejected with the field and entry named.
#include "trpo_ros/core/experience_screen.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/experience_bounds.h"
#include "trpo_ros/sim/samplers.h"

namespace trpo_ros {
namespace {

EnvironmentSettings settingsFor(const std::string& task) {
  EnvironmentSettings settings;
  settings.task = task;
  return settings;
}

StochasticPolicy policyFor(const Environment& env, std::uint64_t seed) {
  PolicyArchitecture architecture;
  architecture.distribution = env.isDiscrete() ? "categorical" : "gaussian";
  architecture.observation_size = env.observationSize();
  architecture.action_size = env.isDiscrete() ? env.numActions() : env.controlSize();
  architecture.hidden_sizes = {16, 16};
  architecture.output_scale = 1.0;
  StochasticPolicy policy(architecture, seed);
  // A normaliser with data, as after a few iterations.
  policy.normalizer().update(Eigen::MatrixXd::Random(env.observationSize(), 50));
  return policy;
}

/// A single-path batch of `num_steps` steps of `policy` on `env`, sampled from `seed`.
ExperienceBatch singlePathBatch(Environment* env, StochasticPolicy* policy, int num_steps,
                                std::uint64_t seed = 0) {
  SinglePathSettings s;
  s.num_steps = num_steps;
  s.seed = seed;
  SinglePathSampler sampler(env, s);
  ExperienceBatch batch;
  sampler.sample(policy, &batch.paths);
  return batch;
}

void expectRejected(const ExperienceBatch& batch, const StochasticPolicy& policy,
                    const ExperienceBounds& bounds, const std::string& fragment) {
  try {
    screenExperience(batch, policy, bounds);
    ADD_FAILURE() << "accepted a batch that should fail with '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

// Every built-in task, and the test models beyond them (test/models): position mode with
// stiff gains and with unlimited actuators, the ant's floating base, a URDF robot.
std::vector<EnvironmentSettings> everyTask() {
  std::vector<EnvironmentSettings> tasks;
  for (const std::string& task : taskNames()) tasks.push_back(settingsFor(task));
  for (const char* file : {"test/models/stiff_pd_arm.yaml", "test/models/unlimited_arm.yaml",
                           "test/ros/data/pd_arm.yaml", "robots/ant/ant.yaml",
                           "robots/cart_double_pendulum/cart_double_pendulum.yaml"}) {
    EnvironmentSettings settings;
    settings.task_file = std::string(TRPO_SOURCE_DIR) + "/" + file;
    tasks.push_back(settings);
  }
  return tasks;
}

TEST(ExperienceScreen, GenuineBatchesOfEveryTaskPass) {
  for (const EnvironmentSettings& settings : everyTask()) {
    Environment env(settings);
    const std::string task = env.task().name;
    const ExperienceBounds bounds = experienceBounds(env, 20);
    ASSERT_EQ(bounds.observation.size(), env.observationSize());
    EXPECT_TRUE(std::isfinite(bounds.reward) && bounds.reward > 0.0) << task;
    StochasticPolicy policy = policyFor(env, 3);
    const ExperienceBatch batch = singlePathBatch(&env, &policy, 600, /*seed=*/5);
    EXPECT_NO_THROW(screenExperience(batch, policy, bounds)) << task;

    VineSettings v;
    v.num_trunks = 2;
    v.trunk_length = 50;
    v.q_values_per_batch = env.isDiscrete() ? 2 * env.numActions() * 4 : 16;
    v.actions_per_state = env.isDiscrete() ? env.numActions() : 4;
    v.rollout_length = 20;
    v.seed = 7;
    VineSampler vine_sampler(&env, v);
    ExperienceBatch vine;
    vine_sampler.sample(&policy, &vine);
    EXPECT_NO_THROW(screenExperience(vine, policy, bounds)) << task << " (vine)";
  }
}

// Position mode's control cost is taken on the applied control tau / gear, which stiff
// gains drive to the actuator's range (pd_arm.xml: +-100), far beyond the [-1, 1] of the
// command: the bound must follow the actuator, or genuine batches are rejected.
TEST(ExperienceScreen, StiffPositionGainsAreBoundedByTheActuatorRange) {
  EnvironmentSettings settings;
  settings.task_file = std::string(TRPO_SOURCE_DIR) + "/test/models/stiff_pd_arm.yaml";
  Environment env(settings);
  const ExperienceBounds bounds = experienceBounds(env, 20);
  // alive 1 + 1e-3 x (100^2 + 100^2).
  EXPECT_DOUBLE_EQ(bounds.reward, 1.0 + 1e-3 * 2e4);
  StochasticPolicy policy = policyFor(env, 3);
  const ExperienceBatch batch = singlePathBatch(&env, &policy, 600, /*seed=*/5);
  // The batch holds rewards beyond a bound taken on the command's [-1, 1] (|u|^2 <= 2).
  EXPECT_GT(batch.paths.rewards.cwiseAbs().maxCoeff(), 1.0 + 1e-3 * 2.0);
  EXPECT_NO_THROW(screenExperience(batch, policy, bounds));
}

TEST(ExperienceScreen, CartpoleBoundsFollowFromTheTask) {
  Environment env(settingsFor("cartpole"));
  const ExperienceBounds bounds = experienceBounds(env, 100);
  EXPECT_EQ(bounds.reward, 1.0);  // +1 per step, nothing else
  EXPECT_EQ(bounds.episode_return, 500.0);
  EXPECT_EQ(bounds.q, 100.0);
  EXPECT_EQ(bounds.observation(0), kMujocoMaxValue);
  Environment hopper(settingsFor("hopper"));
  const ExperienceBounds h = experienceBounds(hopper, 100);
  EXPECT_EQ(h.observation(5), 10.0);  // hopper's velocities are clipped to [-10, 10]
  EXPECT_GT(h.reward, 1e12);          // v_x alone may reach 2e10 / 0.008 s
}

TEST(ExperienceScreen, AbsurdOrForgedValuesAreRejected) {
  Environment env(settingsFor("hopper"));
  const ExperienceBounds bounds = experienceBounds(env, 20);
  StochasticPolicy policy = policyFor(env, 3);
  const ExperienceBatch good = singlePathBatch(&env, &policy, 200);
  ExperienceBatch b = good;
  b.paths.observations(5, 7) = 11.0;  // a clipped velocity beyond its clip
  expectRejected(b, policy, bounds, "paths.observations[5, 7] = 11 is beyond what the task can produce");
  b = good;
  b.paths.observations(0, 3) = 1e300;
  expectRejected(b, policy, bounds, "paths.observations[0, 3] = 1e+300");
  b = good;
  b.paths.final_observations(1, 0) = -2e10;
  expectRejected(b, policy, bounds, "paths.final_observations[1, 0]");
  b = good;
  b.paths.rewards(9) = 1e300;
  expectRejected(b, policy, bounds, "paths.rewards[9] = 1e+300");
  b = good;
  b.paths.episode_returns.push_back(-1e300);
  expectRejected(b, policy, bounds, "paths.episode_returns");
  b = good;
  b.paths.distributions(0, 4) += 0.01;
  expectRejected(b, policy, bounds, "paths.distributions[0, 4]");
  b = good;
  b.paths.actions(2, 11) = b.paths.distributions(2, 11) + 11.0 * std::exp(b.paths.distributions(5, 11));
  expectRejected(b, policy, bounds, "paths.actions[2, 11]");
  b = good;
  b.paths.actions(1, 0) = 1e300;
  expectRejected(b, policy, bounds, "paths.actions[1, 0] = 1e+300");
  // A batch of another policy (another version's theta) is not this version's.
  StochasticPolicy other = policyFor(env, 4);
  expectRejected(good, other, bounds, "is not the distribution of the policy version");
}

TEST(ExperienceScreen, CategoricalActionsMustBeIndices) {
  Environment env(settingsFor("cartpole_discrete"));
  const ExperienceBounds bounds = experienceBounds(env, 20);
  StochasticPolicy policy = policyFor(env, 3);
  const ExperienceBatch good = singlePathBatch(&env, &policy, 100);
  ExperienceBatch b = good;
  b.paths.actions(0, 3) = 0.5;
  expectRejected(b, policy, bounds, "an action index in [0, 2)");
  b.paths.actions(0, 3) = 2.0;
  expectRejected(b, policy, bounds, "paths.actions[0, 3] = 2");
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
