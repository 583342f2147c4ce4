// Tasks and Environment: observation layouts and observation-from-joints, rewards,
// termination and truncation, clamping, reset noise, clear model errors, the cart-pole
// dynamics against Barto et al.'s equations, and exact snapshot/restore.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "trpo_ros/sim/environment.h"

namespace trpo_ros {
namespace {

const std::string kModelDir = TRPO_SOURCE_DIR "/urdf";

EnvironmentSettings settingsFor(const std::string& task, std::uint64_t seed = 1) {
  EnvironmentSettings settings;
  settings.task = task;
  settings.seed = seed;
  if (task == "ant") {  // a task file (robots/ant): a free-joint base
    settings.task.clear();
    settings.task_file = std::string(TRPO_SOURCE_DIR) + "/robots/ant/ant.yaml";
  }
  // Every sim-to-real knob at once (test/sim/data): planar and floating base.
  if (task == "hopper_sim_to_real" || task == "ant_sim_to_real") {
    settings.task.clear();
    settings.task_file = std::string(TRPO_SOURCE_DIR) + "/test/sim/data/" + task + ".yaml";
  }
  return settings;
}

// A fixed control sequence: random controls in [-1, 1] (or random discrete actions).
std::vector<Eigen::VectorXd> randomActions(const Environment& env, int count, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::VectorXd> actions;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd action(env.actionSize());
    if (env.isDiscrete()) {
      action[0] = static_cast<double>(rng.next() % static_cast<std::uint64_t>(env.numActions()));
    } else {
      rng.fillUniform(-1.0, 1.0, action);
    }
    actions.push_back(action);
  }
  return actions;
}

// Everything observable after each step of a replay, to compare bit for bit.
struct Trace {
  std::vector<double> values;
  void record(const Environment& env, const StepResult& result) {
    const auto append = [this](const Eigen::Ref<const Eigen::VectorXd>& v) {
      values.insert(values.end(), v.data(), v.data() + v.size());
    };
    append(env.jointPositions());
    append(env.jointVelocities());
    append(env.observation());
    values.push_back(result.reward);
    values.push_back(result.terminated);
    values.push_back(result.truncated);
    values.push_back(env.time());
    values.push_back(env.episodeStep());
  }
};

// Replays actions; resets when an episode ends so long replays stay meaningful.
Trace replay(Environment* env, const std::vector<Eigen::VectorXd>& actions) {
  Trace trace;
  for (const Eigen::VectorXd& action : actions) {
    const StepResult result = env->step(action);
    trace.record(*env, result);
    if (result.done()) env->reset();
  }
  return trace;
}

::testing::AssertionResult bitIdentical(const Trace& a, const Trace& b) {
  if (a.values.size() != b.values.size()) {
    return ::testing::AssertionFailure() << a.values.size() << " values against " << b.values.size();
  }
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    // Compare representations: NaN-safe and sign-of-zero exact.
    if (std::memcmp(&a.values[i], &b.values[i], sizeof(double)) != 0) {
      return ::testing::AssertionFailure() << "value " << i << ": " << std::hexfloat << a.values[i]
                                           << " against " << b.values[i];
    }
  }
  return ::testing::AssertionSuccess();
}

std::string writeTemporary(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

template <class Exception, class F>
std::string messageOf(F&& f) {
  try {
    f();
  } catch (const Exception& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

TEST(Tasks, EveryTaskLoadsWithItsDocumentedLayout) {
  struct Expected {
    const char* task;
    int observation_size, action_size;
    double dt;
    int episode_limit;
  };
  const Expected expected[] = {
      {"cartpole", 4, 1, 0.02, 500},       {"cartpole_discrete", 4, 1, 0.02, 500},
      {"swimmer", 8, 2, 0.04, 1000},       {"hopper", 11, 3, 0.008, 1000},
      {"walker2d", 17, 6, 0.008, 1000},    {"swimmer_paper", 10, 2, 0.04, 1000},
      {"hopper_paper", 12, 3, 0.008, 1000}, {"walker2d_paper", 18, 6, 0.008, 1000},
      {"ant_v4", 27, 8, 0.05, 1000}};
  const std::vector<std::string> names = taskNames();
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.task);
    EXPECT_NE(std::find(names.begin(), names.end(), e.task), names.end());
    Environment env(settingsFor(e.task));
    EXPECT_EQ(env.observationSize(), e.observation_size);
    EXPECT_EQ(env.observation().size(), e.observation_size);
    EXPECT_EQ(env.actionSize(), e.action_size);
    EXPECT_NEAR(env.dt(), e.dt, 1e-15);
    EXPECT_EQ(env.task().episode_limit, e.episode_limit);
    EXPECT_EQ(env.actuatorNames(), env.task().actuators);
    EXPECT_EQ(env.controlLow().size(), env.controlSize());
    EXPECT_TRUE((env.controlLow().array() == -1.0).all());
    EXPECT_TRUE((env.controlHigh().array() == 1.0).all());
  }
  EXPECT_TRUE(Environment(settingsFor("cartpole_discrete")).isDiscrete());
  EXPECT_EQ(Environment(settingsFor("cartpole_discrete")).numActions(), 2);
}

TEST(Tasks, UnknownTaskListsKnownOnes) {
  const std::string message = messageOf<std::invalid_argument>([] { makeTask("pendulum"); });
  EXPECT_NE(message.find("pendulum"), std::string::npos) << message;
  EXPECT_NE(message.find("walker2d_paper"), std::string::npos) << message;
}

TEST(Tasks, ObservationLayoutsByJoint) {
  // Hopper-v4: qpos[1:] then clip(qvel, -10, 10).
  const Task hopper = makeTask("hopper");
  const std::vector<std::string> joints = {"rootx", "rootz", "rooty", "thigh_joint", "leg_joint", "foot_joint"};
  Eigen::VectorXd pos(6), vel(6), obs;
  pos << 3.0, 1.2, 0.1, -0.2, -0.3, 0.4;
  vel << 20.0, -30.0, 1.0, 2.0, -3.0, 9.5;
  hopper.observationFromJoints(joints, pos, vel, &obs);
  Eigen::VectorXd expected(11);
  expected << 1.2, 0.1, -0.2, -0.3, 0.4, 10.0, -10.0, 1.0, 2.0, -3.0, 9.5;
  EXPECT_EQ(obs, expected);
  // First use: positions from rootz on, then rootx's velocity.
  const std::vector<std::string> first_use = {"rootz", "rooty", "thigh_joint", "leg_joint", "foot_joint", "rootx"};
  EXPECT_EQ(hopper.observationJoints(), first_use);
  // The paper's hopper: all positions and unclipped velocities.
  makeTask("hopper_paper").observationFromJoints(joints, pos, vel, &obs);
  Eigen::VectorXd full(12);
  full << pos, vel;
  EXPECT_EQ(obs, full);
  // Cart-pole: x, theta, x_dot, theta_dot.
  const Task cartpole = makeTask("cartpole");
  Eigen::VectorXd cp_pos(2), cp_vel(2);
  cp_pos << 0.5, -0.1;
  cp_vel << 1.5, 2.5;
  cartpole.observationFromJoints({"pole_joint", "cart_joint"}, cp_pos.reverse(), cp_vel.reverse(), &obs);
  EXPECT_EQ(obs, Eigen::Vector4d(0.5, -0.1, 1.5, 2.5));
}

TEST(Tasks, MissingJointOrSizeMismatchIsAClearError) {
  const Task walker = makeTask("walker2d");
  Eigen::VectorXd obs;
  const Eigen::VectorXd two = Eigen::VectorXd::Zero(2);
  std::string message = messageOf<std::invalid_argument>(
      [&] { walker.observationFromJoints({"rootx", "rootz"}, two, two, &obs); });
  EXPECT_NE(message.find("rooty"), std::string::npos) << message;
  message = messageOf<std::invalid_argument>(
      [&] { walker.observationFromJoints({"rootx", "rootz"}, two, Eigen::VectorXd::Zero(1), &obs); });
  EXPECT_NE(message.find("velocities"), std::string::npos) << message;
}

// A deployed controller reads a JointState: any joint order, extra joints. The
// observation must be the simulator's, bit for bit.
TEST(Environment, ObservationFromJointStateEqualsTheSimulators) {
  for (const std::string& task : taskNames()) {
    SCOPED_TRACE(task);
    Environment env(settingsFor(task, 7));
    if (!env.task().readsOnlyJoints()) continue;  // a floating base: base_state_deploy.test
    const auto actions = randomActions(env, 15, 3);
    for (const Eigen::VectorXd& action : actions) {
      if (env.step(action).done()) env.reset();
    }
    // Reversed order plus an unrelated joint.
    std::vector<std::string> names(env.jointNames().rbegin(), env.jointNames().rend());
    names.push_back("gripper_joint");
    const Eigen::Index n = env.jointPositions().size();
    Eigen::VectorXd pos(n + 1), vel(n + 1);
    pos << env.jointPositions().reverse(), 42.0;
    vel << env.jointVelocities().reverse(), -42.0;
    Eigen::VectorXd obs;
    env.task().observationFromJoints(names, pos, vel, &obs);
    // Sensor noise and memory are not the joint state's (observation_history_test, policy_node).
    EXPECT_EQ(obs, env.noiselessObservation());
    if (env.task().robustness.empty() && !env.task().hasObservationMemory()) {
      EXPECT_EQ(obs, env.observation());
    }
  }
}

// The cart-pole task file with its model replaced, in a temporary folder.
EnvironmentSettings cartpoleWithModel(const std::string& name, const std::string& model_xml) {
  const std::string model = writeTemporary(name + ".xml", model_xml);
  std::ifstream in(TRPO_SOURCE_DIR "/config/tasks/cartpole.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string task = text.str();
  const std::string key = "model: ../../urdf/cartpole.xml";
  task.replace(task.find(key), key.size(), "model: " + model);
  EnvironmentSettings settings;
  settings.task_file = writeTemporary(name + ".yaml", task);
  return settings;
}

TEST(Environment, ModelErrorsNameTheFileAndTheProblem) {
  // Malformed XML: MuJoCo's message is passed on.
  EnvironmentSettings settings =
      cartpoleWithModel("malformed", "<mujoco><worldbody><body></mujoco>");
  std::string message = messageOf<ModelError>([&] { Environment env(settings); });
  EXPECT_NE(message.find("malformed.xml"), std::string::npos) << message;
  EXPECT_NE(message.find("MuJoCo"), std::string::npos) << message;
  EXPECT_NE(message.find("XML"), std::string::npos) << message;

  // A valid model without the task's joints: the key and the model's joints are named.
  settings = cartpoleWithModel("hopper_model", [] {
    std::ifstream in(kModelDir + "/hopper.xml");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }());
  message = messageOf<TaskFileError>([&] { Environment env(settings); });
  EXPECT_NE(message.find(settings.task_file), std::string::npos) << message;
  EXPECT_NE(message.find("observation[0].joints[0]"), std::string::npos) << message;
  EXPECT_NE(message.find("'cart_joint' is not a joint"), std::string::npos) << message;
  EXPECT_NE(message.find("rootz"), std::string::npos) << message;

  // A ball joint where the task needs a 1-DOF joint.
  settings = cartpoleWithModel("ball", R"(<mujoco><worldbody><body name="b">
      <joint name="cart_joint" type="ball"/><geom size="0.1"/>
      <body name="p"><joint name="pole_joint" axis="0 1 0"/><geom size="0.1"/></body>
      </body></worldbody></mujoco>)");
  message = messageOf<TaskFileError>([&] { Environment env(settings); });
  EXPECT_NE(message.find("'cart_joint' is a ball joint"), std::string::npos) << message;

  // Right joints, wrong actuators: the model's actuators are listed.
  settings = cartpoleWithModel("no_motor", R"(<mujoco><worldbody><body name="cart">
      <joint name="cart_joint" type="slide" axis="1 0 0"/><geom size="0.1"/>
      <body name="pole"><joint name="pole_joint" axis="0 1 0"/><geom size="0.1"/></body>
      </body></worldbody><actuator><motor name="push" joint="cart_joint"/></actuator></mujoco>)");
  message = messageOf<TaskFileError>([&] { Environment env(settings); });
  EXPECT_NE(message.find("action.actuators[0]"), std::string::npos) << message;
  EXPECT_NE(message.find("'cart_force' is not an actuator"), std::string::npos) << message;
  EXPECT_NE(message.find("push"), std::string::npos) << message;

  // An unknown task name lists the task files.
  EnvironmentSettings unknown;
  unknown.task = "pendulum";
  message = messageOf<std::invalid_argument>([&] { Environment env(unknown); });
  EXPECT_NE(message.find("pendulum"), std::string::npos) << message;
  EXPECT_NE(message.find("walker2d_paper"), std::string::npos) << message;
}

// The cart-pole with its one actuator replaced by `actuator` (named cart_force).
EnvironmentSettings cartpoleWithActuator(const std::string& name, const std::string& actuator) {
  return cartpoleWithModel(name, R"(<mujoco><worldbody><body name="cart">
      <joint name="cart_joint" type="slide" axis="1 0 0"/><geom size="0.1"/>
      <body name="pole"><joint name="pole_joint" axis="0 1 0"/><geom size="0.1"/></body>
      </body></worldbody><actuator>)" + actuator + "</actuator></mujoco>");
}

// Only effort actuators (a motor's force = gain x control) are trained; any other kind is
// refused when the task loads, naming the actuator and what to write instead, and an
// actuator without a control range is refused in effort mode (no action bound).
TEST(Environment, ActuatorsThatAreNotEffortsAreRefusedWithTheFix) {
  struct Case {
    const char* name;
    const char* actuator;
    std::vector<const char*> fragments;
  };
  const Case cases[] = {
      {"unlimited", R"(<motor name="cart_force" joint="cart_joint" gear="10" ctrllimited="false"/>)",
       {"action.actuators[0]", "'cart_force' has no control range", "ctrlrange", "action.mode: position"}},
      {"servo", R"(<position name="cart_force" joint="cart_joint" kp="40" ctrllimited="true" ctrlrange="-1 1"/>)",
       {"'cart_force' is a position servo (<position kp=\"40\">)", "<motor name=\"cart_force\" joint=\"cart_joint\"",
        "action.mode: position", "stiffness: 40"}},
      {"velocity", R"(<velocity name="cart_force" joint="cart_joint" kv="3" ctrllimited="true" ctrlrange="-1 1"/>)",
       {"'cart_force' is a velocity servo (<velocity kv=\"3\">)", "<motor name=\"cart_force\""}},
      {"general", R"(<general name="cart_force" joint="cart_joint" ctrllimited="true" ctrlrange="-1 1"
                   biastype="affine" biasprm="1 0 0"/>)",
       {"'cart_force' has a gain or bias that is not a motor's", "<motor name=\"cart_force\""}},
      {"filter", R"(<general name="cart_force" joint="cart_joint" ctrllimited="true" ctrlrange="-1 1"
                   dyntype="filter" dynprm="0.1"/>)",
       {"'cart_force' has activation dynamics", "<motor name=\"cart_force\""}},
      {"forcerange", R"(<motor name="cart_force" joint="cart_joint" ctrllimited="true" ctrlrange="-1 1"
                   forcelimited="true" forcerange="-0.5 0.5"/>)",
       {"'cart_force''s forcerange cuts its control range"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const EnvironmentSettings settings = cartpoleWithActuator(c.name, c.actuator);
    const std::string message = messageOf<TaskFileError>([&] { Environment env(settings); });
    EXPECT_NE(message.find(settings.task_file), std::string::npos) << message;
    for (const char* fragment : c.fragments) EXPECT_NE(message.find(fragment), std::string::npos) << message;
  }
}

// A <general> effort actuator with a gain other than 1: effort = gear x gain x control,
// which is what the recipe's gear (deployed efforts) must say.
TEST(Environment, GeneralEffortActuatorsCountTheirGain) {
  const EnvironmentSettings settings = cartpoleWithActuator(
      "gain", R"(<general name="cart_force" joint="cart_joint" gear="2" gainprm="5" ctrllimited="true" ctrlrange="-1 1"/>)");
  Environment env(settings);
  EXPECT_EQ(env.actuatorGear()[0], 10.0);
  env.stepControl(Eigen::VectorXd::Constant(1, 0.5));
  EXPECT_DOUBLE_EQ(env.data()->qfrc_actuator[0], 5.0);  // 10 N per unit x 0.5
}

// The unlimited arm trains in position mode: the command bound is [-1, 1], the PD torque
// is applied unclamped (the actuators have no range to clamp it to).
TEST(Environment, UnlimitedActuatorsTrainInPositionMode) {
  EnvironmentSettings settings;
  settings.task_file = std::string(TRPO_SOURCE_DIR) + "/test/models/unlimited_arm.yaml";
  Environment env(settings);
  EXPECT_TRUE((env.controlLow().array() == -1.0).all());
  EXPECT_TRUE((env.controlHigh().array() == 1.0).all());
  EXPECT_TRUE(std::isinf(env.actuatorHigh()[0]));
  env.stepControl(Eigen::Vector2d(1.0, -1.0));
  // shoulder: tau = 50 (0.8 - q) - 1 q' over gear 2, far beyond any [-1, 1].
  EXPECT_GT(std::abs(env.control()[0]), 1.0);
  EXPECT_TRUE(env.control().allFinite());

  settings.task_file = std::string(TRPO_SOURCE_DIR) + "/test/models/unlimited_arm_effort.yaml";
  const std::string message = messageOf<TaskFileError>([&] { Environment env(settings); });
  EXPECT_NE(message.find("'shoulder_motor' has no control range"), std::string::npos) << message;
  settings.task_file = std::string(TRPO_SOURCE_DIR) + "/test/models/servo_arm.yaml";
  const std::string servo = messageOf<TaskFileError>([&] { Environment env(settings); });
  EXPECT_NE(servo.find("'shoulder_servo' is a position servo (<position kp=\"50\">)"), std::string::npos) << servo;
}

std::vector<std::string> folderEntries(const std::string& folder) {
  std::vector<std::string> entries;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) entries.push_back(entry.path().string());
  std::sort(entries.begin(), entries.end());
  return entries;
}

// A URDF task (the environment adds its motors through a generated MJCF) loads from a
// model folder it may not write to, its mesh still resolving, and writes nothing there.
// Tests run as root, whom file modes do not stop: the load also runs in a child process
// as the user nobody (setuid 65534), for whom the folder (mode 0555) is read-only.
TEST(Environment, UrdfTaskLoadsFromAReadOnlyModelFolder) {
  const std::string folder = ::testing::TempDir() + "mesh_arm_readonly_" + std::to_string(getpid());
  std::filesystem::create_directories(folder);
  for (const char* file : {"mesh_arm.urdf", "mesh_arm.yaml", "mesh_arm_link.stl"}) {
    std::filesystem::copy_file(std::string(TRPO_SOURCE_DIR) + "/test/models/" + file, folder + "/" + file,
                               std::filesystem::copy_options::overwrite_existing);
  }
  std::filesystem::permissions(folder, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec |
                                           std::filesystem::perms::group_read | std::filesystem::perms::group_exec |
                                           std::filesystem::perms::others_read | std::filesystem::perms::others_exec);
  const std::vector<std::string> before = folderEntries(folder);
  EnvironmentSettings settings;
  settings.task_file = folder + "/mesh_arm.yaml";
  const auto load = [&] {
    Environment env(settings);
    env.step(Eigen::VectorXd::Constant(1, 0.5));
    return env.model()->nmesh == 1 && env.model()->nu == 1 && env.control()[0] == 0.5;
  };
  EXPECT_TRUE(load());
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (setgid(65534) != 0 || setuid(65534) != 0) _exit(3);
    if (access(folder.c_str(), W_OK) == 0) _exit(4);  // the folder must be read-only to it
    try {
      _exit(load() ? 0 : 2);
    } catch (const std::exception& error) {
      std::fprintf(stderr, "as nobody: %s\n", error.what());
      _exit(1);
    }
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: the load failed as nobody, 2: wrong model, 3: setuid, 4: folder writable";
  EXPECT_EQ(folderEntries(folder), before) << "something was written next to the model";
  std::filesystem::permissions(folder, std::filesystem::perms::owner_all);
  std::filesystem::remove_all(folder);
}

// A state MuJoCo cannot integrate (here a velocity past its 1e10 limit: its data is reset
// inside mj_step) ends the episode as diverged with reward 0, not as a fresh start whose
// jump back to the initial pose would count as a huge forward velocity.
TEST(Environment, ADivergedStepEndsTheEpisodeWithRewardZero) {
  Environment env(settingsFor("hopper"));
  SimSnapshot state = env.snapshot();
  state.qvel[0] = 1e11;  // m/s, finite
  env.restore(state);
  const StepResult blown = env.step(Eigen::Vector3d::Zero());
  EXPECT_TRUE(blown.diverged);
  EXPECT_TRUE(blown.terminated);
  EXPECT_FALSE(blown.truncated);
  EXPECT_EQ(blown.reward, 0.0);
  EXPECT_EQ(env.divergences(), 1);
  env.reset();
  const StepResult next = env.step(Eigen::Vector3d::Zero());
  EXPECT_FALSE(next.diverged);
  EXPECT_GT(next.reward, 0.0) << "the alive bonus of a healthy step";
  EXPECT_EQ(env.divergences(), 1);
}

TEST(Environment, StepClampsControlsAndRejectsBadActions) {
  Environment env(settingsFor("hopper"));
  env.step(Eigen::Vector3d(5.0, -7.0, 0.25));
  EXPECT_EQ(Eigen::VectorXd(env.control()), Eigen::Vector3d(1.0, -1.0, 0.25));
  EXPECT_EQ(env.episodeStep(), 1);
  EXPECT_NEAR(env.time(), 4 * 0.002, 1e-15);  // frame skip 4
  EXPECT_THROW(env.step(Eigen::Vector2d(0.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(env.step(Eigen::Vector3d(0.0, NAN, 0.0)), std::invalid_argument);

  Environment discrete(settingsFor("cartpole_discrete"));
  discrete.step(Eigen::VectorXd::Constant(1, 0.0));
  EXPECT_EQ(discrete.control()[0], -1.0);
  discrete.step(Eigen::VectorXd::Constant(1, 1.0));
  EXPECT_EQ(discrete.control()[0], 1.0);
  EXPECT_THROW(discrete.step(Eigen::VectorXd::Constant(1, 0.5)), std::invalid_argument);
  EXPECT_THROW(discrete.step(Eigen::VectorXd::Constant(1, 2.0)), std::invalid_argument);
}

TEST(Environment, ResetNoiseIsUniformAroundTheReferencePoseAndSeeded) {
  Environment a(settingsFor("hopper", 11));
  Environment b(settingsFor("hopper", 11));
  EnvironmentSettings other = settingsFor("hopper", 11);
  other.stream = 1;
  Environment c(other);
  EXPECT_EQ(Eigen::VectorXd(a.jointPositions()), Eigen::VectorXd(b.jointPositions()));
  EXPECT_NE(Eigen::VectorXd(a.jointPositions()), Eigen::VectorXd(c.jointPositions()));
  Eigen::VectorXd qpos0(6);
  qpos0 << 0, 1.25, 0, 0, 0, 0;
  for (int i = 0; i < 200; ++i) {
    a.reset();
    EXPECT_LE((a.jointPositions() - qpos0).cwiseAbs().maxCoeff(), 5e-3);
    EXPECT_LE(a.jointVelocities().cwiseAbs().maxCoeff(), 5e-3);
    EXPECT_EQ(a.episodeStep(), 0);
    EXPECT_EQ(a.time(), 0.0);
  }
}

TEST(Environment, RewardsFollowTheTaskFormulas) {
  const Eigen::Vector2d u(0.5, -0.25);
  Environment swimmer(settingsFor("swimmer"));
  double x = swimmer.jointPositions()[0];
  StepResult r = swimmer.step(u);
  EXPECT_NEAR(r.reward, (swimmer.jointPositions()[0] - x) / 0.04 - 1e-4 * u.squaredNorm(), 1e-12);
  EXPECT_FALSE(r.terminated);

  Environment swimmer_paper(settingsFor("swimmer_paper"));
  x = swimmer_paper.jointPositions()[0];
  r = swimmer_paper.step(u);
  EXPECT_NEAR(r.reward, (swimmer_paper.jointPositions()[0] - x) / 0.04 - 1e-5 * u.squaredNorm(), 1e-12);

  const Eigen::Vector3d v(0.3, 0.2, -0.1);
  Environment hopper(settingsFor("hopper"));
  x = hopper.jointPositions()[0];
  r = hopper.step(v);
  EXPECT_NEAR(r.reward, (hopper.jointPositions()[0] - x) / 0.008 + 1.0 - 1e-3 * v.squaredNorm(), 1e-12);

  Environment cartpole(settingsFor("cartpole"));
  EXPECT_EQ(cartpole.step(Eigen::VectorXd::Constant(1, 0.3)).reward, 1.0);
}

TEST(Environment, PaperHopperGivesNoAliveBonusOnTheTerminalStep) {
  for (const std::string task : {"hopper", "hopper_paper"}) {
    SCOPED_TRACE(task);
    Environment env(settingsFor(task));
    SimSnapshot state = env.snapshot();
    state.qpos[2] = 0.19;  // just below the pitch threshold 0.2 rad, turning fast
    state.qvel[2] = 5.0;
    env.restore(state);
    const double x = env.jointPositions()[0];
    const StepResult r = env.step(Eigen::Vector3d::Zero());
    ASSERT_TRUE(r.terminated);
    const double velocity = (env.jointPositions()[0] - x) / env.dt();
    EXPECT_NEAR(r.reward, velocity + (task == std::string("hopper") ? 1.0 : 0.0), 1e-12);
  }
}

TEST(Environment, WalkerPaperPenalisesHardLandingsOnly) {
  Environment plain(settingsFor("walker2d"));
  Environment paper(settingsFor("walker2d_paper"));
  // Standing still: foot forces about the weight, no penalty beyond the formula.
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  // A drop: the robot starts 0.3 m up, moving down at 3 m/s, and lands within a few steps.
  SimSnapshot drop = paper.snapshot();
  drop.qpos[1] = 1.55;
  drop.qvel[1] = -3.0;
  double largest_penalty = 0.0;
  paper.restore(drop);
  for (int i = 0; i < 40; ++i) {
    const double x = paper.jointPositions()[0];
    const StepResult r = paper.step(zero);
    const double velocity = (paper.jointPositions()[0] - x) / paper.dt();
    const double penalty = velocity + (r.terminated ? 0.0 : 1.0) - r.reward;
    EXPECT_GE(penalty, -1e-12);
    largest_penalty = std::max(largest_penalty, penalty);
    if (r.terminated) break;
  }
  EXPECT_GT(largest_penalty, 0.05) << "landing from a drop should be penalised";
  // The benchmark walker has no such term.
  SimSnapshot plain_drop = plain.snapshot();
  plain_drop.qpos = drop.qpos;
  plain_drop.qvel = drop.qvel;
  plain.restore(plain_drop);
  for (int i = 0; i < 40; ++i) {
    const double x = plain.jointPositions()[0];
    const StepResult r = plain.step(zero);
    EXPECT_NEAR(r.reward, (plain.jointPositions()[0] - x) / plain.dt() + 1.0, 1e-12);
    if (r.terminated) break;
  }
}

TEST(Environment, TerminationAndTruncation) {
  Environment hopper(settingsFor("hopper"));
  SimSnapshot state = hopper.snapshot();
  state.qpos[2] = 0.25;  // pitch beyond 0.2 rad
  hopper.restore(state);
  EXPECT_TRUE(hopper.isTerminal());
  EXPECT_TRUE(hopper.step(Eigen::Vector3d::Zero()).terminated);

  // The swimmer never terminates and is truncated exactly at 1000 steps.
  Environment swimmer(settingsFor("swimmer"));
  for (int i = 1; i <= 1000; ++i) {
    const StepResult r = swimmer.step(Eigen::Vector2d(0.5, -0.5));
    ASSERT_FALSE(r.terminated);
    ASSERT_EQ(r.truncated, i == 1000) << "step " << i;
  }
  // Truncation does not hide a termination on the same step.
  Environment cartpole(settingsFor("cartpole"));
  SimSnapshot edge = cartpole.snapshot();
  edge.episode_step = 499;
  edge.qpos[1] = 0.2094;  // 12 degrees is 0.20944 rad
  edge.qvel[1] = 3.0;
  cartpole.restore(edge);
  const StepResult last = cartpole.step(Eigen::VectorXd::Zero(1));
  EXPECT_TRUE(last.terminated);
  EXPECT_FALSE(last.truncated);
}

// The cart-pole model integrates the equations of Barto, Sutton and Anderson (1983)
// (without friction): its accelerations equal theirs in arbitrary states.
TEST(Environment, CartPoleAccelerationsAreBartos) {
  Environment env(settingsFor("cartpole"));
  const mjModel* model = env.model();
  mjData* data = env.data();
  const double g = 9.8, cart_mass = 1.0, pole_mass = 0.1, l = 0.5, max_force = 10.0;
  const double total = cart_mass + pole_mass;
  Rng rng(21);
  for (int trial = 0; trial < 50; ++trial) {
    const double x = rng.uniform(-2.0, 2.0), theta = rng.uniform(-1.5, 1.5);
    const double x_dot = rng.uniform(-3, 3), theta_dot = rng.uniform(-3, 3), u = rng.uniform(-1, 1);
    data->qpos[0] = x;
    data->qpos[1] = theta;
    data->qvel[0] = x_dot;
    data->qvel[1] = theta_dot;
    data->ctrl[0] = u;
    mj_forward(model, data);
    const double force = max_force * u;
    const double s = std::sin(theta), c = std::cos(theta);
    const double temp = (force + pole_mass * l * theta_dot * theta_dot * s) / total;
    const double theta_acc = (g * s - c * temp) / (l * (4.0 / 3.0 - pole_mass * c * c / total));
    const double x_acc = temp - pole_mass * l * theta_acc * c / total;
    EXPECT_NEAR(data->qacc[1], theta_acc, 1e-9 * (1 + std::abs(theta_acc)));
    EXPECT_NEAR(data->qacc[0], x_acc, 1e-9 * (1 + std::abs(x_acc)));
  }
}

TEST(Environment, CartPoleFailsAtTwelveDegreesOrTheTrackEnd) {
  Environment env(settingsFor("cartpole"));
  SimSnapshot state = env.snapshot();
  state.qpos = {0.0, 0.2};
  state.qvel = {0.0, 0.0};
  env.restore(state);
  EXPECT_FALSE(env.isTerminal());
  state.qpos = {0.0, 12.01 * M_PI / 180.0};
  env.restore(state);
  EXPECT_TRUE(env.isTerminal());
  state.qpos = {-2.41, 0.0};
  env.restore(state);
  EXPECT_TRUE(env.isTerminal());
  state.qpos = {2.39, 0.0};
  env.restore(state);
  EXPECT_FALSE(env.isTerminal());
}

// Every field of two snapshots equal (SCOPED_TRACE or `what` says which comparison).
void expectSameSnapshot(const SimSnapshot& a, const SimSnapshot& b, const std::string& what = "") {
  EXPECT_EQ(a.task, b.task) << what;
  EXPECT_EQ(a.qpos, b.qpos) << what;
  EXPECT_EQ(a.qvel, b.qvel) << what;
  EXPECT_EQ(a.act, b.act) << what;
  EXPECT_EQ(a.ctrl, b.ctrl) << what;
  EXPECT_EQ(a.qacc_warmstart, b.qacc_warmstart) << what;
  EXPECT_EQ(a.mocap_pos, b.mocap_pos) << what;
  EXPECT_EQ(a.mocap_quat, b.mocap_quat) << what;
  EXPECT_EQ(a.rng_state, b.rng_state) << what;
  EXPECT_EQ(a.time, b.time) << what;
  EXPECT_EQ(a.episode_step, b.episode_step) << what;
  EXPECT_EQ(a.observation, b.observation) << what;
  EXPECT_EQ(a.randomization, b.randomization) << what;
  EXPECT_EQ(a.action_delay_steps, b.action_delay_steps) << what;
  EXPECT_EQ(a.queued_commands, b.queued_commands) << what;
  EXPECT_EQ(a.command_due_steps, b.command_due_steps) << what;
  EXPECT_EQ(a.pd_targets, b.pd_targets) << what;
  EXPECT_EQ(a.observation_history, b.observation_history) << what;
  EXPECT_EQ(a.last_action, b.last_action) << what;
  EXPECT_EQ(a.push_next, b.push_next) << what;
  EXPECT_EQ(a.push_remaining, b.push_remaining) << what;
  EXPECT_EQ(a.push_force, b.push_force) << what;
  EXPECT_EQ(a.observation_delay_steps, b.observation_delay_steps) << what;
  EXPECT_EQ(a.delayed_readings, b.delayed_readings) << what;
}

// Restoring `good` with `change` applied is refused with a message naming `field`, and
// changes nothing: the environment's snapshot is still `good`.
template <typename Change>
void expectRestoreRejects(Environment* env, const SimSnapshot& good, const Change& change,
                          const std::string& field) {
  SimSnapshot bad = good;
  change(&bad);
  const std::string message = messageOf<std::invalid_argument>([&] { env->restore(bad); });
  EXPECT_NE(message.find("SimState." + field), std::string::npos) << message;
  expectSameSnapshot(env->snapshot(), good, field);
}

// Restore, then replay the same controls: bit-identical, also after the model was
// stepped and reset in between, and in another Environment instance.
TEST(Environment, RestoreReplaysBitIdentically) {
  // The ant (robots/ant) has a free joint, whose quaternion MuJoCo normalises in place,
  // and a forward reward on a body position, which mj_step leaves one substep old.
  // The *_sim_to_real tasks add a randomised model, sensor noise, action delay, pushes,
  // the last action and history: all part of the state.
  for (const std::string task : {"cartpole", "swimmer", "hopper", "walker2d_paper", "ant",
                                 "hopper_sim_to_real", "ant_sim_to_real"}) {
    SCOPED_TRACE(task);
    Environment env(settingsFor(task, 5));
    for (const Eigen::VectorXd& action : randomActions(env, 30, 1)) {
      if (env.step(action).done()) env.reset();
    }
    const SimSnapshot saved = env.snapshot();
    const Eigen::VectorXd saved_observation = env.observation();
    const auto actions = randomActions(env, 300, 2);
    const Trace first = replay(&env, actions);

    // Elsewhere: more steps, resets, other controls.
    for (const Eigen::VectorXd& action : randomActions(env, 200, 3)) {
      if (env.step(action).done()) env.reset();
    }
    env.reset();
    env.restore(saved);
    EXPECT_EQ(env.observation(), saved_observation);
    EXPECT_TRUE(bitIdentical(replay(&env, actions), first));

    Environment other(settingsFor(task, 99));
    other.restore(saved);
    EXPECT_EQ(other.observation(), saved_observation);
    EXPECT_TRUE(bitIdentical(replay(&other, actions), first));

    // A snapshot right after restore is the saved state.
    env.restore(saved);
    expectSameSnapshot(env.snapshot(), saved);
  }
}

// Every state of a randomised, noisy, delayed, pushed episode restores exactly: a restored
// copy steps on bit for bit, through resets (new draws) and pushes.
TEST(Environment, SimToRealStateRestoresAtEveryStep) {
  for (const std::string task : {"hopper_sim_to_real", "ant_sim_to_real"}) {
    SCOPED_TRACE(task);
    Environment env(settingsFor(task, 11));
    Environment other(settingsFor(task, 12));
    const auto actions = randomActions(env, 400, 8);
    int resets = 0;
    for (std::size_t i = 0; i < actions.size(); ++i) {
      other.restore(env.snapshot());
      ASSERT_EQ(other.observation(), env.observation()) << "step " << i;
      const StepResult a = env.step(actions[i]);
      const StepResult b = other.step(actions[i]);
      ASSERT_EQ(a.reward, b.reward) << "step " << i;
      ASSERT_EQ(other.observation(), env.observation()) << "step " << i;
      ASSERT_EQ(other.snapshot().qpos, env.snapshot().qpos) << "step " << i;
      if (a.done()) {
        env.reset();
        ++resets;
      }
    }
    EXPECT_GT(resets, 1);
  }
}

// MuJoCo normalises a free joint's quaternion in place whenever it computes positions;
// a restore must still give the state as saved, observation included, at every state
// (about one step in ten differs in the last bit otherwise).
TEST(Environment, RestoreKeepsTheQuaternionAsSaved) {
  Environment env(settingsFor("ant", 5));
  Environment other(settingsFor("ant", 6));
  int compared = 0;
  for (const Eigen::VectorXd& action : randomActions(env, 200, 4)) {
    if (env.step(action).done()) env.reset();
    const SimSnapshot saved = env.snapshot();
    other.restore(saved);
    ASSERT_EQ(other.snapshot().qpos, saved.qpos) << "step " << compared;
    ASSERT_EQ(other.observation(), env.observation()) << "step " << compared;
    ++compared;
  }
}

// Body poses brought up to date (as the simulator node does for TF) change nothing of
// the future.
TEST(Environment, UpdatingBodyPosesLeavesTheTrajectory) {
  Environment env(settingsFor("ant", 5));
  const SimSnapshot start = env.snapshot();
  const auto actions = randomActions(env, 200, 7);
  const Trace plain = replay(&env, actions);
  env.restore(start);
  Trace looked_at;
  for (const Eigen::VectorXd& action : actions) {
    const StepResult result = env.step(action);
    env.updateBodyPoses();
    looked_at.record(env, result);
    if (result.done()) env.reset();
  }
  EXPECT_TRUE(bitIdentical(looked_at, plain));
}

// A quaternion of another norm than 1 is no orientation: refused by name, nothing changed.
TEST(Environment, RestoreRefusesAQuaternionThatIsNoRotation) {
  Environment env(settingsFor("ant", 5));
  env.step(Eigen::VectorXd::Constant(8, 0.3));
  const SimSnapshot before = env.snapshot();
  for (const double w : {2.0, 0.0, 1.0 + 2 * Environment::kQuaternionNormTolerance}) {
    SimSnapshot bad = before;
    bad.qpos[3] = w;
    bad.qpos[4] = bad.qpos[5] = bad.qpos[6] = 0.0;
    const std::string message = messageOf<std::invalid_argument>([&] { env.restore(bad); });
    EXPECT_EQ(message.rfind("SimState.qpos[3..6]: a joint's orientation quaternion of norm ", 0), 0u)
        << message;
    EXPECT_EQ(env.snapshot().qpos, before.qpos) << "w " << w;
  }
  // Within the tolerance (a hand-typed 0.7071): restored as given.
  SimSnapshot typed = before;
  typed.qpos[3] = 0.7071;
  typed.qpos[4] = typed.qpos[5] = 0.0;
  typed.qpos[6] = 0.7071;
  env.restore(typed);
  EXPECT_EQ(env.snapshot().qpos, typed.qpos);
}

// Without the warm start, replays with contacts differ (in the last bits): the snapshot
// must carry it.
TEST(Environment, WarmStartIsPartOfTheState) {
  Environment env(settingsFor("walker2d", 5));
  for (int i = 0; i < 60; ++i) env.step(Eigen::VectorXd::Zero(6));  // standing on its feet
  ASSERT_GT(env.data()->ncon, 0);
  SimSnapshot saved = env.snapshot();
  const auto actions = randomActions(env, 100, 2);
  const Trace first = replay(&env, actions);
  std::fill(saved.qacc_warmstart.begin(), saved.qacc_warmstart.end(), 0.0);
  env.restore(saved);
  EXPECT_FALSE(bitIdentical(replay(&env, actions), first));
}

TEST(Environment, RestoreValidatesEveryFieldAndChangesNothingOnError) {
  Environment env(settingsFor("hopper"));
  env.step(Eigen::Vector3d(0.1, 0.2, 0.3));
  const SimSnapshot good = env.snapshot();
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->task = "walker2d"; }, "task");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->qpos.pop_back(); }, "qpos");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->qvel[2] = NAN; }, "qvel");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->act.push_back(0.0); }, "act");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->ctrl.push_back(0.0); }, "ctrl");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->qacc_warmstart[0] = INFINITY; },
                       "qacc_warmstart");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->mocap_pos.push_back(0.0); },
                       "mocap_pos");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->mocap_quat = {1, 0, 0, 0}; },
                       "mocap_quat");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->rng_state = {0, 0, 0, 0}; },
                       "rng_state");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->rng_state.pop_back(); }, "rng_state");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->time = NAN; }, "time");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->episode_step = 1001; }, "episode_step");
  // A task without sim-to-real terms has none of their state.
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->randomization = {1.0}; },
                       "randomization");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->last_action = {0.0, 0.0, 0.0}; },
                       "last_action: set, but task 'hopper' has no sim-to-real terms");
}

TEST(Environment, RestoreRefusesImpossibleSimToRealStateAndChangesNothing) {
  Environment env(settingsFor("hopper_sim_to_real", 3));
  for (int i = 0; i < 20; ++i) env.step(Eigen::Vector3d(0.3, -0.2, 0.1));
  const SimSnapshot good = env.snapshot();
  ASSERT_FALSE(good.queued_commands.empty() && good.action_delay_steps > 0);
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->randomization[0] = 0.0; },
                       "randomization[0] (randomization[0])");  // a mass scale of 0
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->randomization[0] = -1.0; },
                       "randomization[0]");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->randomization[4] = -100.0; },
                       "randomization[4]");  // the torso's added mass: no mass left
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->randomization.pop_back(); },
                       "randomization");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->observation.pop_back(); },
                       "observation");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->observation[3] = NAN; }, "observation");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->action_delay_steps = 1000; },
                       "action_delay_steps");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->queued_commands.push_back(0.0); },
                       "queued_commands");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->observation_history.pop_back(); },
                       "observation_history");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->last_action.push_back(0.0); },
                       "last_action");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->push_next[0] = 0; },
                       "push_next[0]");  // already past
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->push_force.pop_back(); },
                       "push_next / push_remaining / push_force");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->push_remaining[1] = 1000; },
                       "push_remaining[1]");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->pd_targets = {0.0, 0.0, 0.0}; },
                       "pd_targets");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->delayed_readings.pop_back(); },
                       "delayed_readings");
  expectRestoreRejects(&env, good, [](SimSnapshot* s) { s->observation_delay_steps = 100; },
                       "observation_delay_steps");
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
