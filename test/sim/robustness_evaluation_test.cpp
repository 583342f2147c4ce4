// Robustness evaluation (sim/robustness_evaluation.h): a cell is the policy's mean action in
// the task with the cell's fixed sim-to-real terms, seeded per episode; results do not
// depend on the thread count; a policy for another task is refused.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <sstream>
#include <stdexcept>
#include <string>

#include "trpo_ros/sim/deployable_policy.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/robustness_evaluation.h"

namespace trpo_ros {
namespace {

// A hopper policy with random weights (it hops badly, which is enough to differ by world).
PolicyFileContents hopperPolicy(std::uint64_t seed = 3) {
  EnvironmentSettings settings;
  settings.task = "hopper";
  Environment environment(settings);
  PolicyArchitecture architecture;
  architecture.observation_size = environment.observationSize();
  architecture.action_size = environment.actionSize();
  architecture.hidden_sizes = {16};
  architecture.output_scale = 1.0;
  architecture.initial_log_std = -1.0;
  StochasticPolicy policy(architecture, seed);
  return deployablePolicy(environment, policy, 1);
}

TEST(RobustnessEvaluation, NominalCellIsThePolicysMeanActionSeededPerEpisode) {
  const PolicyFileContents contents = hopperPolicy();
  const Task task = makeTask("hopper");
  const CellResult cell = evaluateCell(contents, task, WorldPerturbation(), 3, 11);
  ASSERT_EQ(cell.returns.size(), 3u);
  // The same by hand: the task's own environment, reset from (seed, episode).
  EnvironmentSettings settings;
  settings.task = "hopper";
  Environment environment(settings);
  StochasticPolicy policy = makePolicy(contents);
  Eigen::VectorXd action(policy.actionSize());
  for (int e = 0; e < 3; ++e) {
    environment.seed(11, static_cast<std::uint64_t>(e));
    environment.reset();
    double total = 0.0;
    int steps = 0;
    for (StepResult r; !r.done(); ++steps) {
      policy.meanAction(environment.observation(), action);
      r = environment.step(action);
      total += r.reward;
    }
    EXPECT_EQ(cell.returns[static_cast<std::size_t>(e)], total) << "episode " << e;
    EXPECT_EQ(cell.steps[static_cast<std::size_t>(e)], steps);
  }
}

TEST(RobustnessEvaluation, PerturbedTaskHoldsTheCellsFixedTerms) {
  const Task task = makeTask("hopper");
  WorldPerturbation world;
  world.mass_scale = 1.2;
  world.motor_strength = 0.9;
  world.action_delay = 0.02;
  world.observation_noise = 2.0;
  world.push = 0.5;
  const Task perturbed = perturbedTask(task, world);
  const Robustness& r = perturbed.robustness;
  ASSERT_EQ(r.randomization.size(), 2u);  // friction stays nominal: no term
  EXPECT_EQ(r.randomization[0].quantity, RandomizedQuantity::kBodyMass);
  EXPECT_EQ(r.randomization[0].low, 1.2);
  EXPECT_EQ(r.randomization[0].high, 1.2);
  EXPECT_EQ(r.randomization[1].quantity, RandomizedQuantity::kActuatorStrength);
  EXPECT_TRUE(r.action_delay.enabled);
  EXPECT_EQ(r.action_delay.low, 0.02);
  EXPECT_EQ(r.action_delay.high, 0.02);
  // Hopper: 5 joint positions (0.01 at level 1), 6 joint velocities clipped at 10 (0.75).
  ASSERT_EQ(r.observation_noise.size(), 11u);
  for (int i = 0; i < 11; ++i) {
    EXPECT_EQ(r.observation_noise[static_cast<std::size_t>(i)].index, i);
    EXPECT_DOUBLE_EQ(r.observation_noise[static_cast<std::size_t>(i)].scale, i < 5 ? 0.02 : 1.5);
  }
  ASSERT_EQ(r.perturbation.size(), 1u);
  EXPECT_EQ(r.perturbation[0].body, "torso");  // the hopper's root body
  EXPECT_EQ(r.perturbation[0].low, -0.5);
  EXPECT_EQ(r.perturbation[0].high, 0.5);
  EXPECT_EQ(r.perturbation[0].interval_low, kPushIntervalSeconds);
  EXPECT_TRUE(perturbedTask(task, WorldPerturbation()).robustness.empty());
}

TEST(RobustnessEvaluation, EachKnobChangesTheReturnsAndTheThreadCountDoesNot) {
  const PolicyFileContents contents = hopperPolicy();
  const Task task = makeTask("hopper");
  const std::vector<GridCell> cells = robustnessGrid(
      {parseSweep("mass_scale=0.5:1.5:2"), parseSweep("friction_scale=0.3:0.3:1"),
       parseSweep("motor_strength=0.5:0.5:1"), parseSweep("action_delay=0.02:0.02:1"),
       parseSweep("observation_noise=1:1:1")},
      false);
  ASSERT_EQ(cells.size(), 7u);
  GridEvaluation one;
  one.episodes = 2;
  one.seed = 5;
  one.threads = 1;
  GridEvaluation three = one;
  three.threads = 3;
  const std::vector<CellResult> a = evaluateGrid(contents, task, cells, one);
  const std::vector<CellResult> b = evaluateGrid(contents, task, cells, three);
  ASSERT_EQ(a.size(), cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    EXPECT_EQ(a[i].returns, b[i].returns) << "cell " << i;
    EXPECT_EQ(a[i].falls, b[i].falls);
    if (i > 0) {
      EXPECT_NE(a[i].returns, a[0].returns)
          << "cell " << i << " (" << cells[i].swept << ") plays as the nominal world";
    }
  }
  const std::string csv = robustnessCsv(cells, a);
  std::istringstream lines(csv);
  std::string header, nominal;
  std::getline(lines, header);
  std::getline(lines, nominal);
  EXPECT_EQ(header.rfind("cell,swept,mass_scale,friction_scale,motor_strength,action_delay,"
                         "observation_noise,push,episodes,mean_return",
                         0),
            0u)
      << header;
  EXPECT_EQ(nominal.rfind("0,nominal,1,1,1,0,0,0,2,", 0), 0u) << nominal;
  EXPECT_EQ(header.substr(header.size() - 29), ",fraction_of_nominal,diverged") << header;
  EXPECT_EQ(nominal.substr(nominal.size() - 4), ",1,0")
      << "fraction of nominal 1, no episode diverged: " << nominal;
}

// Cart-pole, the linear policy u = 0.2 x + 3 theta + 0.3 xdot + 0.5 thetadot that balances
// through the 500-step limit (test/ros/deploy_helpers.h): 10 s, so pushes every 2 s come.
PolicyFileContents balancingCartpolePolicy() {
  EnvironmentSettings settings;
  settings.task = "cartpole";
  Environment environment(settings);
  PolicyArchitecture architecture;
  architecture.observation_size = 4;
  architecture.action_size = 1;
  architecture.observation_clip = 10.0;
  StochasticPolicy policy(architecture);
  Eigen::VectorXd theta(6);
  theta << 0.2, 3.0, 0.3, 0.5, 0.0, -1.0;
  policy.setTheta(theta);
  return deployablePolicy(environment, policy, 1);
}

TEST(RobustnessEvaluation, PushesKickTheRootBody) {
  const PolicyFileContents contents = balancingCartpolePolicy();
  const Task task = makeTask("cartpole");
  EXPECT_EQ(rootBody(task), "cart");
  const CellResult nominal = evaluateCell(contents, task, WorldPerturbation(), 3, 0);
  EXPECT_EQ(nominal.returns, std::vector<double>(3, 500.0)) << "the policy balances";
  WorldPerturbation pushed;
  pushed.push = 3.0;
  const CellResult kicked = evaluateCell(contents, task, pushed, 3, 0);
  EXPECT_LT(kicked.mean(), 500.0) << "3 m/s kicks of the cart every 2 s never toppled the pole";
  EXPECT_GT(kicked.min(), 2.0 / 0.02) << "an episode ended before the first push";
}

// The friction cell is the world training's geom_friction draw of that value makes: every
// geom's sliding coefficient (not torsional or rolling) times the value, from the nominal
// model at every reset (not compounded), whatever the task's own terms.
TEST(RobustnessEvaluation, FrictionCellIsTrainingsDrawOfThatScale) {
  const Task nominal_task = makeTask("hopper");
  EnvironmentSettings nominal_settings;
  nominal_settings.task_definition = nominal_task;
  const Environment nominal(nominal_settings);
  const int ngeom = nominal.model()->ngeom;
  const std::vector<double> nominal_friction(nominal.model()->geom_friction,
                                             nominal.model()->geom_friction + 3 * ngeom);
  // Training: hopper with every geom's friction drawn from [0.5, 1.5], plus a mass term.
  Task training_task = nominal_task;
  RandomizationTerm friction;
  friction.quantity = RandomizedQuantity::kGeomFriction;
  friction.low = 0.5;
  friction.high = 1.5;
  friction.key = "randomization[0]";
  RandomizationTerm mass;
  mass.low = 0.8;
  mass.high = 1.2;
  mass.key = "randomization[1]";
  training_task.robustness.randomization = {friction, mass};
  EnvironmentSettings training_settings;
  training_settings.task_definition = training_task;
  Environment training(training_settings);
  training.seed(4);
  training.reset();
  const double drawn = training.randomizationDraws()[0];
  ASSERT_NE(drawn, 1.0);
  WorldPerturbation world;
  world.friction_scale = drawn;
  EnvironmentSettings cell_settings;
  // The training task's own terms are replaced by the cell's.
  cell_settings.task_definition = perturbedTask(training_task, world);
  Environment cell(cell_settings);
  for (int reset = 0; reset < 3; ++reset) {
    cell.seed(0, static_cast<std::uint64_t>(reset));
    cell.reset();
    for (int i = 0; i < 3 * ngeom; ++i) {
      const double expected = i % 3 == 0 ? nominal_friction[i] * drawn : nominal_friction[i];
      EXPECT_EQ(cell.model()->geom_friction[i], expected) << "reset " << reset << ", entry " << i;
      EXPECT_EQ(cell.model()->geom_friction[i], training.model()->geom_friction[i]);
    }
    EXPECT_EQ(cell.model()->body_mass[1], nominal.model()->body_mass[1]) << "the mass term stayed";
  }
}

TEST(RobustnessEvaluation, RefusesAPolicyForAnotherTask) {
  const PolicyFileContents contents = hopperPolicy();
  try {
    checkPolicyFitsTask(contents, makeTask("walker2d"));
    FAIL() << "a hopper policy was accepted for walker2d";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("trained on task hopper"), std::string::npos)
        << error.what();
  }
  PolicyFileContents other = contents;
  other.joint_names.pop_back();
  EXPECT_THROW(checkPolicyFitsTask(other, makeTask("hopper")), std::invalid_argument);
  EXPECT_THROW(evaluateGrid(contents, makeTask("walker2d"),
                            robustnessGrid({parseSweep("push=1:1:1")}, false), GridEvaluation()),
               std::invalid_argument);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
