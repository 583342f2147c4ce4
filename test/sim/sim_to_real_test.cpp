// The Environment's sim-to-real terms do what config/tasks.md says: model draws scale the
// nominal values (never compounding) within their ranges, shared or per element; a
// delayed command acts exactly round(d / timestep) MuJoCo steps later; sensor noise stays
// within its scale and never touches last_action; history holds the previous observations
// newest first, padded at reset; pushes change the motion only from their step on; the
// nominal mode and an in-memory Task.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <string>
#include <vector>

#include "trpo_ros/sim/environment.h"

namespace trpo_ros {
namespace {

const std::string kData = TRPO_SOURCE_DIR "/test/sim/data/";

Task hopperWith(const std::string& yaml, const std::string& observation_extra = "") {
  Task task = makeTask("hopper");
  std::string text = task.source_text + yaml;
  if (!observation_extra.empty()) {
    const std::string from = "    clip: 10\n";
    text.replace(text.find(from), from.size(), "    clip: 10\n" + observation_extra);
  }
  return parseTaskFile(text, task.source_file);
}

EnvironmentSettings settingsFor() {
  EnvironmentSettings settings;
  settings.task = "hopper";
  settings.seed = 1;
  return settings;
}

EnvironmentSettings inMemory(const Task& task, std::uint64_t seed = 1) {
  EnvironmentSettings settings;
  settings.task_definition = task;
  settings.seed = seed;
  return settings;
}

TEST(SimToReal, ModelDrawsScaleTheNominalAndNeverCompound) {
  const Task task = hopperWith(R"(
randomization:
  - {type: body_mass, bodies: all, range: [0.8, 1.2], per_element: true}
  - {type: geom_friction, geoms: all, range: [0.5, 1.25]}
  - {type: actuator_strength, actuators: [leg_motor], range: [0.9, 1.1]}
)");
  Environment nominal(settingsFor());
  Environment env(inMemory(task));
  const mjModel* m0 = nominal.model();
  const mjModel* m = env.model();
  ASSERT_EQ(env.randomizationDraws().size(), 4u + 1u + 1u);  // 4 bodies, shared, shared
  std::vector<double> first_masses;
  for (int episode = 0; episode < 50; ++episode) {
    env.reset();
    const std::vector<double>& draws = env.randomizationDraws();
    for (int b = 1; b < m->nbody; ++b) {
      const double scale = draws[static_cast<std::size_t>(b - 1)];
      EXPECT_GE(scale, 0.8);
      EXPECT_LT(scale, 1.2);
      EXPECT_EQ(m->body_mass[b], m0->body_mass[b] * scale);  // the nominal's, not the last draw's
      EXPECT_EQ(m->body_inertia[3 * b + 1], m0->body_inertia[3 * b + 1] * scale);
    }
    for (int g = 0; g < m->ngeom; ++g) {
      EXPECT_EQ(m->geom_friction[3 * g], m0->geom_friction[3 * g] * draws[4]);  // one shared draw
      EXPECT_EQ(m->geom_friction[3 * g + 1], m0->geom_friction[3 * g + 1]);     // torsional kept
    }
    EXPECT_EQ(m->actuator_gear[6 * 1], m0->actuator_gear[6 * 1] * draws[5]);
    EXPECT_EQ(m->actuator_gear[0], m0->actuator_gear[0]);
    EXPECT_EQ(env.actuatorGear(), nominal.actuatorGear());  // a controller keeps the nominal gear
    // Derived constants follow the drawn masses.
    double total = 0.0;
    for (int b = 1; b < m->nbody; ++b) total += m->body_mass[b];
    EXPECT_NEAR(m->body_subtreemass[1], total, 1e-12);
    if (episode == 0) first_masses.assign(m->body_mass, m->body_mass + m->nbody);
  }
  EXPECT_NE(std::vector<double>(m->body_mass, m->body_mass + m->nbody), first_masses);
}

TEST(SimToReal, AFixedTermIsExactlyItsValue) {
  const Task task = hopperWith(R"(
randomization:
  - {type: body_mass, bodies: [torso], range: [1.25, 1.25], distribution: log_uniform}
  - {type: body_com_offset, bodies: [thigh], range: [0.01, 0.01]}
)");
  Environment nominal(settingsFor());
  Environment env(inMemory(task));
  const int torso = mj_name2id(env.model(), mjOBJ_BODY, "torso");
  const int thigh = mj_name2id(env.model(), mjOBJ_BODY, "thigh");
  EXPECT_EQ(env.model()->body_mass[torso], nominal.model()->body_mass[torso] * 1.25);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(env.model()->body_ipos[3 * thigh + i], nominal.model()->body_ipos[3 * thigh + i] + 0.01);
  }
}

TEST(SimToReal, ATaskWithoutTermsDrawsNothingMore) {
  // The same seed gives the same generator state after reset and steps: no extra draws.
  Environment a(settingsFor());
  Environment b(inMemory(makeTask("hopper")));
  for (int i = 0; i < 30; ++i) {
    a.step(Eigen::Vector3d(0.5, -0.5, 0.2));
    b.step(Eigen::Vector3d(0.5, -0.5, 0.2));
  }
  EXPECT_EQ(a.snapshot().rng_state, b.snapshot().rng_state);
  EXPECT_EQ(a.observation(), b.observation());
  EXPECT_TRUE(a.snapshot().observation.empty());
}

TEST(SimToReal, ADelayedCommandActsThatManyMuJoCoStepsLater) {
  // hopper: timestep 0.002 s, frame skip 4. 10 ms = 5 MuJoCo steps: the command of step k
  // acts from the second MuJoCo step of step k + 1.
  Environment env(inMemory(hopperWith("action_delay: [0.01, 0.01]\n")));
  EXPECT_EQ(env.actionDelaySteps(), 5);
  const Eigen::Vector3d a1(0.5, -0.25, 0.75), a2(-0.5, 0.25, 0.125), a3(1.0, 1.0, 1.0);
  env.step(a1);
  EXPECT_EQ(Eigen::VectorXd(env.control()), Eigen::VectorXd::Zero(3));  // the reset's command
  env.step(a2);
  EXPECT_EQ(Eigen::VectorXd(env.control()), Eigen::VectorXd(a1));
  env.step(a3);
  EXPECT_EQ(Eigen::VectorXd(env.control()), Eigen::VectorXd(a2));
  // 2 ms: 1 MuJoCo step; 0: at once (as without the key).
  Environment short_delay(inMemory(hopperWith("action_delay: [0.002, 0.002]\n")));
  short_delay.step(a1);
  EXPECT_EQ(Eigen::VectorXd(short_delay.control()), Eigen::VectorXd(a1));
  EXPECT_EQ(short_delay.actionDelaySteps(), 1);
  Environment none(inMemory(hopperWith("action_delay: [0.0, 0.0]\n")));
  Environment plain(settingsFor());
  for (int i = 0; i < 20; ++i) {
    none.step(a1 * std::sin(i));
    plain.step(a1 * std::sin(i));
    ASSERT_EQ(none.jointPositions(), plain.jointPositions()) << i;
  }
}

TEST(SimToReal, ADelayedObservationIsTheReadingOfKStepsBefore) {
  // hopper dt = 0.008 s: 16 ms = 2 environment steps. The last action is not delayed.
  const Task task = hopperWith("observation_delay: [0.016, 0.016]\n", "  - {type: last_action}\n");
  Environment env(inMemory(task));
  ASSERT_EQ(env.observationDelaySteps(), 2);
  std::vector<Eigen::VectorXd> readings = {env.noiselessObservation().head(11)};
  EXPECT_EQ(Eigen::VectorXd(env.observation().head(11)), readings[0]);
  for (int i = 1; i < 30; ++i) {
    const Eigen::Vector3d command(0.2 * std::sin(i), 0.3, -0.1);
    env.step(command);
    readings.push_back(env.noiselessObservation().head(11));
    EXPECT_EQ(Eigen::VectorXd(env.observation().head(11)), readings[static_cast<std::size_t>(std::max(0, i - 2))]) << i;
    EXPECT_EQ(Eigen::VectorXd(env.observation().tail(3)), Eigen::VectorXd(command)) << i;
  }
}

TEST(SimToReal, DelaysAreDrawnPerEpisodeWithinTheRange) {
  Environment env(inMemory(hopperWith("action_delay: [0.0, 0.02]\n")));
  std::vector<int> seen(11, 0);
  for (int episode = 0; episode < 200; ++episode) {
    env.reset();
    ASSERT_GE(env.actionDelaySteps(), 0);
    ASSERT_LE(env.actionDelaySteps(), 10);
    ++seen[static_cast<std::size_t>(env.actionDelaySteps())];
  }
  for (int d = 1; d < 10; ++d) EXPECT_GT(seen[static_cast<std::size_t>(d)], 0) << d;
}

TEST(SimToReal, NoiseStaysWithinItsScaleOnTheNamedEntriesOnly) {
  const Task task = hopperWith("observation_noise:\n  - {type: joint_velocity, joints: [thigh_joint], scale: 0.1}\n"
                               "  - {index: 0, scale: 0.01}\n",
                               "  - {type: last_action}\n");
  Environment env(inMemory(task));
  const int thigh_velocity = 5 + 3;  // velocities: rootx, rootz, rooty, thigh_joint, ...
  double largest = 0.0;
  for (int i = 0; i < 200; ++i) {
    env.step(Eigen::Vector3d(0.3, 0.3, -0.3));
    const Eigen::VectorXd difference = env.observation() - env.noiselessObservation();
    for (Eigen::Index e = 0; e < difference.size(); ++e) {
      if (e == 0) {
        EXPECT_LE(std::abs(difference[e]), 0.01);
      } else if (e == thigh_velocity) {
        EXPECT_LE(std::abs(difference[e]), 0.1 + 1e-12);  // clip 10 may only shrink it
        largest = std::max(largest, std::abs(difference[e]));
      } else if (e >= 11) {  // last_action: exact
        EXPECT_EQ(env.observation()[e], Eigen::Vector3d(0.3, 0.3, -0.3)[e - 11]);
      } else {
        EXPECT_EQ(difference[e], 0.0) << e;
      }
    }
    if (env.isTerminal()) env.reset();
  }
  EXPECT_GT(largest, 0.05);  // the noise is there
  // Nominal: no noise, no draws.
  EnvironmentSettings nominal = inMemory(task);
  nominal.nominal = true;
  Environment exact(nominal);
  exact.step(Eigen::Vector3d(0.3, 0.3, -0.3));
  EXPECT_EQ(exact.observation().head(11), exact.noiselessObservation().head(11));
  EXPECT_EQ(exact.observation()[11], 0.3);  // the observation keeps last_action
}

TEST(SimToReal, HistoryHoldsThePreviousObservationsNewestFirst) {
  const Task task = hopperWith("", "    history: 3\n  - {type: last_action, history: 2}\n");
  Environment env(inMemory(task));
  ASSERT_EQ(env.observationSize(), 5 + 18 + 6);
  std::vector<Eigen::VectorXd> velocities = {env.noiselessObservation().segment(5, 6)};
  std::vector<Eigen::VectorXd> commands = {Eigen::VectorXd::Zero(3)};
  // At reset the past is the first observation, and the last action 0.
  EXPECT_EQ(Eigen::VectorXd(env.observation().segment(11, 6)), velocities[0]);
  EXPECT_EQ(Eigen::VectorXd(env.observation().segment(17, 6)), velocities[0]);
  EXPECT_EQ(Eigen::VectorXd(env.observation().segment(23, 6)), Eigen::VectorXd::Zero(6));
  Rng rng(4);
  for (int i = 0; i < 40; ++i) {
    Eigen::VectorXd action(3);
    rng.fillUniform(-1.5, 1.5, action);  // clamped to [-1, 1]: last_action is the clamped one
    env.step(action);
    velocities.insert(velocities.begin(), env.noiselessObservation().segment(5, 6));
    commands.insert(commands.begin(), action.cwiseMax(-1.0).cwiseMin(1.0));
    const Eigen::VectorXd& o = env.observation();
    EXPECT_EQ(Eigen::VectorXd(o.segment(5, 6)), velocities[0]);
    EXPECT_EQ(Eigen::VectorXd(o.segment(11, 6)), velocities[1]);
    EXPECT_EQ(Eigen::VectorXd(o.segment(17, 6)), velocities[std::min<std::size_t>(2, velocities.size() - 1)]);
    EXPECT_EQ(Eigen::VectorXd(o.segment(23, 3)), commands[0]);
    EXPECT_EQ(Eigen::VectorXd(o.segment(26, 3)), commands[1]);
    if (env.isTerminal()) break;
  }
}

// What policy_node does (PolicyController::answer): the observation from the joint state
// (Task::observationFromJoints), completed by its own ObservationHistory fed with the
// commands it sends; a state offered again (the same stamp) is repeated. It equals the
// simulator's observation bit for bit, at every step and after resets.
TEST(SimToReal, TheControllersMemoryEqualsTheSimulatorsBitForBit) {
  const Task task = hopperWith("", "    history: 3\n  - {type: last_action, history: 2}\n");
  Environment env(inMemory(task, 9));
  ObservationHistory controller(task);
  Eigen::VectorXd observation;
  const auto answer = [&](bool again) {
    env.task().observationFromJoints(env.jointNames(), env.jointPositions(), env.jointVelocities(),
                                     &observation);
    if (again) {
      controller.repeat(observation);
    } else {
      controller.complete(observation);
    }
  };
  Rng rng(12);
  int episodes = 0;
  for (int i = 0; i < 300; ++i) {
    answer(false);
    ASSERT_EQ(observation, env.observation()) << "step " << i;
    Eigen::VectorXd command(3);
    rng.fillUniform(-1.0, 1.0, command);
    controller.setLastCommand(command);
    if (i % 7 == 3) {  // the same state offered again: the same observation
      answer(true);
      ASSERT_EQ(observation, env.observation()) << "step " << i << " again";
      rng.fillUniform(-1.0, 1.0, command);
      controller.setLastCommand(command);
    }
    if (env.step(command).done()) {
      env.reset();
      controller.clear();  // a new episode: a controller started afresh
      ++episodes;
    }
  }
  EXPECT_GT(episodes, 0);
}

TEST(SimToReal, APushChangesTheMotionFromItsStepOn) {
  // One velocity push of +1 m/s along x on the torso (the whole robot's subtree) after
  // 0.1 s = 50 MuJoCo steps: step 12's third MuJoCo step.
  const Task task = hopperWith(
      "perturbation:\n  - {type: velocity, body: torso, axes: [x], range: [1, 1], interval: [0.1, 0.1]}\n");
  Environment pushed(inMemory(task));
  Environment plain(inMemory(makeTask("hopper")));
  for (int i = 0; i < 12; ++i) {
    pushed.step(Eigen::Vector3d::Zero());
    plain.step(Eigen::Vector3d::Zero());
    ASSERT_EQ(pushed.jointVelocities(), plain.jointVelocities()) << i;
  }
  pushed.step(Eigen::Vector3d::Zero());
  plain.step(Eigen::Vector3d::Zero());
  // rootx is the first joint: the robot moves forward about 1 m/s faster.
  EXPECT_GT(pushed.jointVelocities()[0] - plain.jointVelocities()[0], 0.5);
}

TEST(SimToReal, PdGainsAreRandomisedInPositionMode) {
  Task task = loadTaskFile(TRPO_SOURCE_DIR "/test/ros/data/pd_arm.yaml");
  task.robustness.randomization.push_back([] {
    RandomizationTerm term;
    term.quantity = RandomizedQuantity::kPdStiffness;
    term.low = term.high = 2.0;
    term.key = "randomization[0]";
    return term;
  }());
  Environment stiff(inMemory(task, 3));
  task.robustness.randomization.clear();
  Environment plain(inMemory(task, 3));
  // A step's control is the PD torque of the state before it (frame skip 1).
  stiff.step(Eigen::Vector2d(1.0, -1.0));
  plain.step(Eigen::Vector2d(1.0, -1.0));
  stiff.step(Eigen::Vector2d(1.0, -1.0));
  plain.step(Eigen::Vector2d(1.0, -1.0));
  EXPECT_NE(Eigen::VectorXd(stiff.control()), Eigen::VectorXd(plain.control()));
}

TEST(SimToReal, AnInMemoryTaskIsBoundAsAFileIs) {
  Task task = makeTask("hopper");
  RandomizationTerm term;
  term.quantity = RandomizedQuantity::kBodyMass;
  term.names = {"torsoo"};
  term.low = term.high = 1.1;
  term.key = "randomization[0]";
  task.robustness.randomization.push_back(term);
  try {
    Environment env(inMemory(task));
    ADD_FAILURE() << "an unknown body was accepted";
  } catch (const TaskFileError& e) {
    EXPECT_NE(std::string(e.what()).find("'torsoo' is not a body"), std::string::npos) << e.what();
  }
  task.robustness.randomization[0].names = {"torso"};
  task.robustness.randomization[0].low = 0.0;
  task.robustness.randomization[0].high = 0.0;
  EXPECT_THROW(Environment env(inMemory(task)), TaskFileError);  // a scale of 0
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
