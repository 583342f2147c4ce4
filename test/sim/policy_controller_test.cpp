// The deployed controller without ROS (policy_controller.h): built from a policy file's
// contents alone (no model), or refusing what it cannot run with the reason; its
// observation (last_action and history included) equals the Environment's bit for bit; its
// command is the command mapping of the clamped mean action, efforts or position targets;
// it decimates joint states to the control rate, answers a state offered again without
// advancing its memory, and the watchdog's zero command restarts the schedule.
#include "trpo_ros/sim/policy_controller.h"

#include <algorithm>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "trpo_ros/sim/deployable_policy.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/random.h"
#include "trpo_ros/sim/task_file.h"

namespace trpo_ros {
namespace {

const std::string kModels = TRPO_SOURCE_DIR "/test/models/";

/// Hopper, with the controller's memory (history and last_action) in its observation.
Task hopperWithMemory() {
  const Task task = makeTask("hopper");
  std::string text = task.source_text;
  const std::string from = "    clip: 10\n";
  text.replace(text.find(from), from.size(),
               from + "    history: 2\n  - {type: last_action, history: 1}\n");
  return parseTaskFile(text, task.source_file);
}

/// A policy of random weights for `environment`'s task (output scale 1: some actions leave
/// the control range and are clamped), as the learner saves it.
PolicyFileContents policyFor(const Environment& environment, std::uint64_t seed = 4) {
  PolicyArchitecture a;
  a.observation_size = environment.observationSize();
  a.action_size = environment.actionSize();
  a.hidden_sizes = {8};
  a.output_scale = 1.0;
  return deployablePolicy(environment, StochasticPolicy(a, seed), 7);
}

/// The recipe's task definition with a model file no computer has: a controller built
/// from it must not load a model.
void withoutModel(PolicyFileContents* contents) {
  std::istringstream in(contents->recipe.task_definition);
  std::string line, definition;
  while (std::getline(in, line)) {
    if (line.rfind("model:", 0) == 0) line = "model: /nonexistent/robot.xml";
    definition += line + "\n";
  }
  contents->recipe.task_definition = definition;
}

std::vector<double> toVector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

PolicyController::Answer answerState(PolicyController* controller, const Environment& env,
                                     double stamp) {
  return controller->answer(env.jointNames(), toVector(env.jointPositions()),
                            toVector(env.jointVelocities()), stamp, TaskInputs());
}

EnvironmentSettings inMemory(const Task& task) {
  EnvironmentSettings settings;
  settings.task_definition = task;
  settings.seed = 3;
  return settings;
}

TEST(PolicyController, APolicyFileAloneIsEnough) {
  Environment env(inMemory(hopperWithMemory()));
  PolicyFileContents contents = policyFor(env);
  withoutModel(&contents);
  PolicyControllerSettings settings;
  settings.task_directory = "/nonexistent";  // the task cannot resolve by name either
  const PolicyController controller(contents, settings);
  EXPECT_EQ(controller.task().name, "hopper");
  EXPECT_EQ(controller.period(), env.dt());
  EXPECT_EQ(controller.commandNames(), env.actuatorNames());
  EXPECT_FALSE(controller.baseNeeds().odometry || controller.baseNeeds().imu);
  EXPECT_EQ(controller.contents().policy_version, 7u);

  settings.control_rate = 50.0;
  EXPECT_EQ(PolicyController(contents, settings).period(), 1.0 / 50.0);
}

TEST(PolicyController, ItsObservationAndCommandAreTheSimulatorsBitForBit) {
  // Normalized units: the command is the control the Environment applies, and the
  // last_action it observes next.
  const Task task = hopperWithMemory();
  Environment env(inMemory(task));
  const PolicyFileContents contents = policyFor(env);
  PolicyControllerSettings settings;
  settings.command_units = CommandUnits::kNormalized;
  PolicyController controller(contents, settings);
  StochasticPolicy policy = makePolicy(contents);
  Eigen::VectorXd mean(policy.actionSize());
  int clamped = 0;
  int episodes = 0;
  double stamp = 1.0;
  for (int i = 0; i < 200; ++i) {
    ASSERT_EQ(answerState(&controller, env, stamp), PolicyController::Answer::kCommand);
    ASSERT_EQ(controller.observation(), env.observation()) << "step " << i;
    policy.meanAction(env.observation(), mean);
    const Eigen::VectorXd expected = mean.cwiseMax(env.controlLow()).cwiseMin(env.controlHigh());
    ASSERT_EQ(controller.command(), expected) << "step " << i;
    clamped += expected != mean;
    if (i % 9 == 4) {  // the same state offered again: the same answer, memory not advanced
      ASSERT_EQ(answerState(&controller, env, stamp), PolicyController::Answer::kCommand);
      ASSERT_EQ(controller.observation(), env.observation()) << "step " << i << " again";
      ASSERT_EQ(controller.command(), expected);
    }
    stamp += controller.period();
    if (env.stepControl(controller.command()).done()) {
      env.reset();
      controller = PolicyController(contents, settings);  // a new episode: a fresh controller
      ++episodes;
    }
  }
  EXPECT_GT(clamped, 0);
  EXPECT_GT(episodes, 0);
}

TEST(PolicyController, EffortsAreTheGearTimesTheClampedControl) {
  EnvironmentSettings hopper;
  hopper.task = "hopper";
  Environment env(hopper);
  const PolicyFileContents contents = policyFor(env);
  PolicyController controller(contents, PolicyControllerSettings());
  StochasticPolicy policy = makePolicy(contents);
  Eigen::VectorXd mean(policy.actionSize());
  ASSERT_EQ(answerState(&controller, env, 1.0), PolicyController::Answer::kCommand);
  policy.meanAction(env.observation(), mean);
  for (Eigen::Index a = 0; a < mean.size(); ++a) {
    const double control = std::clamp(mean[a], env.controlLow()[a], env.controlHigh()[a]);
    EXPECT_EQ(controller.command()[a], env.actuatorGear()[a] * control) << "actuator " << a;
  }
  controller.commandZero();
  EXPECT_EQ(controller.command(), Eigen::VectorXd::Zero(env.controlSize()));
}

TEST(PolicyController, PositionModeCommandsTargetsNamedByJoint) {
  EnvironmentSettings arm;
  arm.task_file = kModels + "unlimited_arm.yaml";
  Environment env(arm);
  PolicyFileContents contents = policyFor(env);
  withoutModel(&contents);
  PolicyController controller(contents, PolicyControllerSettings());
  EXPECT_EQ(controller.commandNames(), env.actuatorJoints());
  StochasticPolicy policy = makePolicy(contents);
  Eigen::VectorXd mean(policy.actionSize());
  ASSERT_EQ(answerState(&controller, env, 1.0), PolicyController::Answer::kCommand);
  policy.meanAction(env.observation(), mean);
  const std::vector<PdGains>& pd = env.task().pd;
  for (Eigen::Index a = 0; a < mean.size(); ++a) {
    const PdGains& gains = pd[static_cast<std::size_t>(a)];
    EXPECT_EQ(controller.command()[a],
              gains.default_position + gains.scale * std::clamp(mean[a], -1.0, 1.0));
  }
  controller.commandZero();  // action 0: the default pose
  EXPECT_EQ(controller.command(), Eigen::Vector2d(0.3, -0.4));
}

class PolicyControllerSchedule : public ::testing::Test {
 protected:
  PolicyControllerSchedule() : env_(settings()), controller_(policyFor(env_), PolicyControllerSettings()) {}
  static EnvironmentSettings settings() {
    EnvironmentSettings s;
    s.task = "hopper";
    return s;
  }
  PolicyController::Answer at(double stamp) { return answerState(&controller_, env_, stamp); }

  Environment env_;
  PolicyController controller_;
};

TEST_F(PolicyControllerSchedule, AFasterStreamIsDecimatedToTheControlRate) {
  const double p = controller_.period();
  using A = PolicyController::Answer;
  EXPECT_EQ(at(10.0), A::kCommand);
  EXPECT_EQ(at(10.0 + 0.25 * p), A::kDecimated);
  EXPECT_EQ(at(10.0 + 0.45 * p), A::kDecimated);
  EXPECT_EQ(at(10.0 + 0.6 * p), A::kCommand);  // within half a period of the instant
  EXPECT_EQ(at(10.0 + 0.6 * p), A::kCommand);  // the same state again
  EXPECT_EQ(at(10.0 + 1.2 * p), A::kDecimated);  // the schedule keeps its grid: next 10 + 2p
  EXPECT_EQ(at(10.0 + 2.0 * p), A::kCommand);
  EXPECT_EQ(at(10.0 + 9.0 * p), A::kCommand);  // late by more than a period: restarts
  EXPECT_EQ(at(10.0 + 9.4 * p), A::kDecimated);
  EXPECT_EQ(at(5.0), A::kCommand);  // the clock jumped back
  EXPECT_EQ(at(5.0 + 0.2 * p), A::kDecimated);
}

TEST_F(PolicyControllerSchedule, TheWatchdogsZeroCommandRestartsTheSchedule) {
  const double p = controller_.period();
  EXPECT_EQ(at(10.0), PolicyController::Answer::kCommand);
  controller_.commandZero();
  EXPECT_EQ(controller_.command(), Eigen::VectorXd::Zero(env_.controlSize()));
  EXPECT_EQ(at(10.0 + 0.25 * p), PolicyController::Answer::kCommand);
}

TEST_F(PolicyControllerSchedule, ABadJointStateIsRefusedAndChangesNothing) {
  const double p = controller_.period();
  EXPECT_EQ(at(10.0), PolicyController::Answer::kCommand);
  const Eigen::VectorXd command = controller_.command();
  std::vector<std::string> names = env_.jointNames();
  names.push_back("tail");
  std::vector<double> positions = toVector(env_.jointPositions()), velocities = toVector(env_.jointVelocities());
  positions.push_back(0.0);
  velocities.push_back(0.0);
  try {
    controller_.answer(names, positions, velocities, 10.0 + p, TaskInputs());
    FAIL() << "an unknown joint accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("unknown joint 'tail'"), std::string::npos) << error.what();
  }
  positions = toVector(env_.jointPositions());
  velocities = toVector(env_.jointVelocities());
  positions[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(controller_.answer(env_.jointNames(), positions, velocities, 10.0 + p, TaskInputs()),
               std::invalid_argument);
  EXPECT_EQ(controller_.command(), command);
  EXPECT_EQ(at(10.0 + 0.25 * p), PolicyController::Answer::kDecimated);  // the schedule of 10.0
  EXPECT_EQ(at(10.0 + p), PolicyController::Answer::kCommand);
}

TEST(PolicyController, WhatItCannotRunIsRefusedWithTheReason) {
  EnvironmentSettings hopper;
  hopper.task = "hopper";
  const Environment env(hopper);
  const auto refusal = [](const PolicyFileContents& contents, const PolicyControllerSettings& settings) {
    try {
      PolicyController controller(contents, settings);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("(accepted)");
  };
  const PolicyFileContents good = policyFor(env);
  PolicyControllerSettings other_task;
  other_task.task_file = TRPO_SOURCE_DIR "/config/tasks/walker2d.yaml";
  EXPECT_NE(refusal(good, other_task).find("policy is for task 'hopper', ~task_file"),
            std::string::npos);

  PolicyFileContents wrong_size = good;
  wrong_size.recipe.task_definition = makeTask("walker2d").source_text;
  wrong_size.task = "walker2d";
  EXPECT_NE(refusal(wrong_size, PolicyControllerSettings()).find("does not fit task 'walker2d'"),
            std::string::npos);

  PolicyFileContents no_gear = good;
  no_gear.recipe.actuator_gear[1] = 0.0;
  EXPECT_NE(refusal(no_gear, PolicyControllerSettings()).find("has gear 0"), std::string::npos);
  PolicyControllerSettings normalized;
  normalized.command_units = CommandUnits::kNormalized;
  EXPECT_EQ(refusal(no_gear, normalized), "(accepted)");

  PolicyControllerSettings too_slow;
  too_slow.control_rate = 1e-320;  // a period of 1e320 s: not a time
  EXPECT_NE(refusal(good, too_slow).find("control period inf s is not a positive time"),
            std::string::npos);

  // A version-1 file carries no recipe: its task resolves by name, and the model is loaded.
  PolicyFileContents version1 = good;
  version1.recipe = DeploymentRecipe();
  PolicyControllerSettings nowhere;
  nowhere.task_directory = "/nonexistent";
  EXPECT_NE(refusal(version1, nowhere).find("hopper"), std::string::npos);
  const PolicyController resolved(version1, PolicyControllerSettings());
  EXPECT_EQ(resolved.period(), env.dt());
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
