// The task file's sim-to-real keys (randomization, observation_noise, action_delay,
// perturbation) and observation memory (last_action, history): read into the Task as
// documented in config/tasks.md, and every mistake refused naming the file, the key and the
// choices, before anything runs.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/task_file.h"

namespace trpo_ros {
namespace {

const std::string kTasks = TRPO_SOURCE_DIR "/config/tasks";
const std::string kPath = "/tmp/robust_hopper.yaml";

std::string hopperText() {
  std::ifstream in(kTasks + "/hopper.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::string from = "model: ../../urdf/hopper.xml";
  s.replace(s.find(from), from.size(), "model: " TRPO_SOURCE_DIR "/urdf/hopper.xml");
  return s;
}

Task hopperPlus(const std::string& yaml) { return parseTaskFile(hopperText() + yaml, kPath); }

// The parse error of the hopper task with `yaml` appended.
std::string parseError(const std::string& yaml) {
  try {
    hopperPlus(yaml);
  } catch (const TaskFileError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << yaml;
  return "";
}

// The error binding the hopper task with `yaml` appended to its model.
std::string bindError(const std::string& yaml) {
  const std::string path = ::testing::TempDir() + "robust_bind.yaml";
  std::ofstream(path) << hopperText() + yaml;
  EnvironmentSettings settings;
  settings.task_file = path;
  try {
    Environment environment(settings);
  } catch (const TaskFileError& e) {
    return e.what();
  }
  ADD_FAILURE() << "bound: " << yaml;
  return "";
}

void expectMentions(const std::string& message, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) {
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' missing from: " << message;
  }
}

TEST(RobustnessFile, BuiltInTasksHaveNoneOfTheKnobs) {
  for (const std::string& name : taskNames()) {
    if (name.find("robust") != std::string::npos) continue;
    const Task task = makeTask(name);
    EXPECT_TRUE(task.robustness.empty()) << name;
    EXPECT_FALSE(task.hasObservationMemory()) << name;
  }
}

TEST(RobustnessFile, ReadsEveryKey) {
  const Task task = hopperPlus(R"(
randomization:
  - {type: body_mass, bodies: all, range: [0.8, 1.2]}
  - {type: body_added_mass, bodies: [torso], range: [-1, 3], per_element: true}
  - {type: body_com_offset, bodies: [torso, thigh], range: [-0.01, 0.01]}
  - {type: geom_friction, geoms: all, range: [0.5, 1.25], distribution: log_uniform}
  - {type: joint_damping, joints: [thigh_joint], range: [0.5, 1.5]}
  - {type: joint_armature, joints: all, range: [1, 1]}
  - {type: actuator_strength, actuators: all, range: [0.9, 1.1]}
observation_noise:
  - {type: joint_position, scale: 0.01}
  - {type: joint_velocity, joints: [thigh_joint], scale: 0.1, distribution: normal}
  - {index: 0, scale: 0.005}
action_delay: [0.0, 0.02]
observation_delay: [0.008, 0.016]
perturbation:
  - {type: velocity, body: torso, axes: [x, z], range: [-0.5, 0.5], interval: [2, 4]}
  - {type: force, body: foot, range: [-20, 20], interval: [1, 1], duration: 0.1}
)");
  const Robustness& r = task.robustness;
  ASSERT_EQ(r.randomization.size(), 7u);
  EXPECT_EQ(r.randomization[0].quantity, RandomizedQuantity::kBodyMass);
  EXPECT_TRUE(r.randomization[0].names.empty());  // all
  EXPECT_FALSE(r.randomization[0].per_element);
  EXPECT_EQ(r.randomization[1].quantity, RandomizedQuantity::kBodyAddedMass);
  EXPECT_EQ(r.randomization[1].low, -1.0);
  EXPECT_TRUE(r.randomization[1].per_element);
  EXPECT_EQ(r.randomization[2].names, (std::vector<std::string>{"torso", "thigh"}));
  EXPECT_EQ(r.randomization[3].distribution, DrawDistribution::kLogUniform);
  EXPECT_EQ(r.randomization[5].low, r.randomization[5].high);  // a fixed value is allowed
  EXPECT_EQ(r.randomization[6].key, "randomization[6]");
  ASSERT_EQ(r.observation_noise.size(), 3u);
  EXPECT_EQ(r.observation_noise[0].type, "joint_position");
  EXPECT_FALSE(r.observation_noise[0].normal);
  EXPECT_TRUE(r.observation_noise[1].normal);
  EXPECT_EQ(r.observation_noise[1].joints, std::vector<std::string>{"thigh_joint"});
  EXPECT_EQ(r.observation_noise[2].index, 0);
  EXPECT_TRUE(r.action_delay.enabled);
  EXPECT_EQ(r.action_delay.high, 0.02);
  EXPECT_TRUE(r.observation_delay.enabled);
  EXPECT_EQ(r.observation_delay.low, 0.008);
  ASSERT_EQ(r.perturbation.size(), 2u);
  EXPECT_EQ(r.perturbation[0].axes, (std::vector<int>{0, 2}));
  EXPECT_EQ(r.perturbation[1].kind, PushKind::kForce);
  EXPECT_EQ(r.perturbation[1].axes, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(r.perturbation[1].duration, 0.1);
  EXPECT_FALSE(r.empty());
}

TEST(RobustnessFile, LastActionAndHistoryExpandNewestFirst) {
  std::string text = hopperText();
  const std::string from = "    clip: 10\n";
  text.replace(text.find(from), from.size(), "    clip: 10\n    history: 3\n  - {type: last_action, history: 2}\n");
  const Task task = parseTaskFile(text, kPath);
  const Task nominal = makeTask("hopper");
  // 5 positions, 3 x 6 velocities (now, 1 and 2 steps back), 2 x 3 actions.
  ASSERT_EQ(task.observationSize(), 5 + 18 + 6);
  EXPECT_TRUE(task.hasObservationMemory());
  EXPECT_TRUE(task.readsOnlyJoints());  // the last action is the controller's own
  for (int i = 0; i < 11; ++i) {
    EXPECT_EQ(task.observation[i].lag, 0);
    EXPECT_EQ(task.observation[i].name, nominal.observation[i].name);
  }
  for (int lag = 1; lag < 3; ++lag) {
    for (int j = 0; j < 6; ++j) {
      const ObservationEntry& e = task.observation[5 + 6 * lag + j];
      EXPECT_EQ(e.lag, lag);
      EXPECT_EQ(e.quantity, Quantity::kJointVelocity);
      EXPECT_EQ(e.name, task.observation[5 + j].name);
      EXPECT_EQ(e.clip, 10.0);
    }
  }
  for (int a = 0; a < 6; ++a) {
    const ObservationEntry& e = task.observation[23 + a];
    EXPECT_EQ(e.quantity, Quantity::kLastAction);
    EXPECT_EQ(e.component, a % 3);
    EXPECT_EQ(e.lag, a / 3);
  }
}

TEST(RobustnessFile, RefusesMistakesNamingFileKeyAndChoices) {
  expectMentions(parseError("randomization:\n  - {type: body_weight, bodies: all, range: [1, 2]}\n"),
                 {kPath, "randomization[0].type", "'body_weight'", "body_mass", "pd_damping"});
  expectMentions(parseError("randomization:\n  - {type: body_mass, bodys: all, range: [1, 2]}\n"),
                 {"randomization[0].bodys", "unknown key", "bodies"});
  expectMentions(parseError("randomization:\n  - {type: body_mass, bodies: all, range: [1.2, 0.8]}\n"),
                 {"randomization[0].range", "low must be <= high"});
  expectMentions(parseError("randomization:\n  - {type: geom_friction, geoms: all, range: [0, 1]}\n"),
                 {"randomization[0].range", "scale must be > 0"});
  expectMentions(parseError("randomization:\n  - {type: body_mass, bodies: none, range: [1, 2]}\n"),
                 {"randomization[0].bodies", "'all' or a list"});
  expectMentions(parseError("randomization:\n  - {type: body_com_offset, bodies: all, range: [-1, 1], "
                            "distribution: log_uniform}\n"),
                 {"randomization[0].distribution", "above 0"});
  expectMentions(parseError("randomization:\n  - {type: pd_stiffness, actuators: all, range: [0.8, 1.3]}\n"),
                 {"randomization[0].type", "action.mode position"});
  expectMentions(parseError("randomization:\n  - {type: actuator_strength, actuators: [knee], range: [1, 2]}\n"),
                 {"randomization[0].actuators[0]", "'knee'", "thigh_motor, leg_motor, foot_motor"});
  expectMentions(parseError("observation_noise:\n  - {type: joint_position, scale: 0}\n"),
                 {"observation_noise[0].scale", "must be > 0"});
  expectMentions(parseError("observation_noise:\n  - {type: base_height, scale: 1}\n"),
                 {"observation_noise[0].type", "'base_height'", "joint_position, joint_velocity"});
  expectMentions(parseError("observation_noise:\n  - {type: joint_velocity, joints: [knee], scale: 1}\n"),
                 {"observation_noise[0].joints[0]", "'knee'"});
  expectMentions(parseError("observation_noise:\n  - {index: 11, scale: 1}\n"),
                 {"observation_noise[0].index", "past the observation's 11"});
  expectMentions(parseError("observation_noise:\n  - {scale: 1}\n"), {"observation_noise[0]", "type", "index"});
  expectMentions(parseError("action_delay: [0.02, 0.01]\n"), {"action_delay", "low must be <= high"});
  expectMentions(parseError("action_delay: [-0.01, 0.01]\n"), {"action_delay", ">= 0"});
  // Finite but impossible: refused, not simulated.
  expectMentions(parseError("action_delay: [0, 1.0e6]\n"), {"action_delay", "at most 1 s", "got high"});
  expectMentions(parseError("observation_delay: [0, 2]\n"), {"observation_delay", "at most 1 s"});
  expectMentions(parseError("randomization:\n  - {type: geom_friction, geoms: all, range: [0.5, 1.0e308]}\n"),
                 {"randomization[0].range", "at most 100"});
  expectMentions(parseError("perturbation:\n  - {type: velocity, body: torso, range: [-1.0e6, 0.5], interval: [1, 2]}\n"),
                 {"perturbation[0].range", "at most 100 m/s", "-1e+06"});
  expectMentions(parseError("perturbation:\n  - {type: force, body: torso, range: [0, 1.0e300], interval: [1, 2], "
                            "duration: 0.1}\n"),
                 {"perturbation[0].range", "at most 100000 N"});
  expectMentions(parseError("observation_delay: [0.02, 0.01]\n"), {"observation_delay", "low must be <= high"});
  expectMentions(parseError("observation_delay: 0.01\n"), {"observation_delay", "expected a list"});
  expectMentions(parseError("perturbation:\n  - {type: kick, body: torso, range: [0, 1], interval: [1, 2]}\n"),
                 {"perturbation[0].type", "velocity, force"});
  expectMentions(parseError("perturbation:\n  - {type: velocity, body: torso, axes: [w], range: [0, 1], "
                            "interval: [1, 2]}\n"),
                 {"perturbation[0].axes[0]", "x, y, z"});
  expectMentions(parseError("perturbation:\n  - {type: velocity, body: torso, range: [0, 1], interval: [0, 2]}\n"),
                 {"perturbation[0].interval", "> 0"});
  expectMentions(parseError("perturbation:\n  - {type: force, body: torso, range: [0, 1], interval: [1, 2]}\n"),
                 {"perturbation[0].duration", "missing"});
  expectMentions(parseError("randomisation: []\n"), {"randomisation", "unknown key", "randomization"});
}

TEST(RobustnessFile, HistoryAndLastActionMistakes) {
  std::string text = hopperText();
  const std::string from = "    clip: 10\n";
  const auto with = [&](const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    try {
      parseTaskFile(t, kPath);
    } catch (const TaskFileError& e) {
      return std::string(e.what());
    }
    ADD_FAILURE() << "accepted: " << to;
    return std::string();
  };
  expectMentions(with("    clip: 10\n    history: 0\n"), {"observation[1].history", "integer >= 1"});
  expectMentions(with("    clip: 10\n  - {type: last_action, joints: [a]}\n"),
                 {"observation[2].joints", "unknown key"});
  // A bound on a past value or the last action: refused (bounds read the current state).
  std::string bounded = text;
  bounded.replace(bounded.find(from), from.size(), "    clip: 10\n  - {type: last_action}\n");
  const std::string healthy = "  healthy:\n";
  bounded.replace(bounded.find(healthy), healthy.size(),
                  healthy + "    - {type: observation, index: 11, range: [-1, 1]}\n");
  try {
    parseTaskFile(bounded, kPath);
    ADD_FAILURE() << "a bound on last_action was accepted";
  } catch (const TaskFileError& e) {
    expectMentions(e.what(), {"termination.healthy", "index", "last action"});
  }
}

TEST(RobustnessFile, UnknownModelNamesAreRefusedWhenBound) {
  expectMentions(bindError("randomization:\n  - {type: body_mass, bodies: [torsoo], range: [1, 2]}\n"),
                 {"randomization[0].bodies[0]", "'torsoo'", "torso", "thigh"});
  expectMentions(bindError("randomization:\n  - {type: geom_friction, geoms: [sole], range: [1, 2]}\n"),
                 {"randomization[0].geoms[0]", "'sole'", "foot_geom"});
  expectMentions(bindError("randomization:\n  - {type: joint_damping, joints: [knee], range: [1, 2]}\n"),
                 {"randomization[0].joints[0]", "'knee'", "thigh_joint"});
  expectMentions(bindError("randomization:\n  - {type: body_added_mass, bodies: [foot], range: [-100, 1]}\n"),
                 {"randomization[0].range", "foot", "mass"});
  expectMentions(bindError("perturbation:\n  - {type: velocity, body: hand, range: [0, 1], interval: [1, 2]}\n"),
                 {"perturbation[0].body", "'hand'", "torso"});
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
