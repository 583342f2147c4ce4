// Task files: every kind of mistake is refused with a message naming the file, the key and
// the valid choices; floating bases (free joints) observed in the base frame; contact
// forces; reset noise; the PD action mode's torques; URDF models with declared actuators.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/task_file.h"

namespace trpo_ros {
namespace {

const std::string kTasks = TRPO_SOURCE_DIR "/config/tasks";

std::string writeTemporary(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the task text";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The hopper task file with one edit, written beside nothing: its model path made absolute.
std::string hopperWith(const std::string& from, const std::string& to, const std::string& name) {
  std::string text = readFile(kTasks + "/hopper.yaml");
  text = replaced(text, "model: ../../urdf/hopper.xml", "model: " TRPO_SOURCE_DIR "/urdf/hopper.xml");
  if (!from.empty()) text = replaced(text, from, to);
  return writeTemporary(name + ".yaml", text);
}

// The message of the error constructing an Environment from a task file throws.
std::string errorOf(const std::string& task_file) {
  EnvironmentSettings settings;
  settings.task_file = task_file;
  try {
    Environment env(settings);
  } catch (const TaskFileError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a TaskFileError: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "task file " << task_file << " was accepted";
  return "";
}

void expectMentions(const std::string& message, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) {
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' missing from: " << message;
  }
}

TEST(TaskFile, BuiltInTasksLoadByNameAndByFile) {
  for (const std::string& name : taskNames()) {
    SCOPED_TRACE(name);
    const Task by_name = makeTask(name);
    const Task by_file = loadTaskFile(kTasks + "/" + name + ".yaml");
    EXPECT_EQ(by_name.name, name);
    EXPECT_EQ(by_file.name, name);
    EXPECT_EQ(by_file.observationSize(), by_name.observationSize());
  }
  EXPECT_GE(taskNames().size(), 8u);
}

TEST(TaskFile, UnknownJointNamesTheKeyAndTheModelsJoints) {
  const std::string file = hopperWith("joints: [rootz, rooty, thigh_joint", "joints: [rootz, knee, thigh_joint", "bad_joint");
  expectMentions(errorOf(file), {file, "observation[0].joints[1]", "'knee' is not a joint",
                                 "rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint"});
}

TEST(TaskFile, UnknownBodyNamesTheModelsBodies) {
  const std::string file = hopperWith("reward:\n", "reward:\n  - {type: contact_cost, bodies: [shin], weight: 1.0}\n", "bad_body");
  expectMentions(errorOf(file), {file, "reward[0].bodies[0]", "'shin' is not a body", "torso", "foot"});
  const std::string observed = hopperWith(
      "observation:\n", "observation:\n  - {type: contact_force, bodies: [torso, shin]}\n", "bad_body2");
  expectMentions(errorOf(observed), {"observation[0].bodies[1]", "'shin' is not a body", "thigh"});
}

TEST(TaskFile, UnknownGeomNamesTheModelsGeoms) {
  const std::string file = hopperWith("reward:\n", "reward:\n  - {type: foot_impact, geoms: [sole], weight: 0.1}\n", "bad_geom");
  expectMentions(errorOf(file), {file, "reward[0].geoms[0]", "'sole' is not a geom", "foot_geom"});
}

TEST(TaskFile, UnknownOrMisorderedActuatorNamesTheModelsActuators) {
  const std::string file = hopperWith("[thigh_motor, leg_motor, foot_motor]", "[thigh_motor, knee_motor, foot_motor]", "bad_actuator");
  expectMentions(errorOf(file), {file, "action.actuators[1]", "'knee_motor' is not an actuator",
                                 "thigh_motor, leg_motor, foot_motor"});
  const std::string order = hopperWith("[thigh_motor, leg_motor, foot_motor]", "[leg_motor, thigh_motor, foot_motor]", "actuator_order");
  expectMentions(errorOf(order), {"action.actuators", "in the model's order: thigh_motor, leg_motor, foot_motor"});
}

TEST(TaskFile, WrongTypesAreRefused) {
  expectMentions(errorOf(hopperWith("frame_skip: 4", "frame_skip: four", "type1")),
                 {"frame_skip", "expected a number, got 'four'"});
  expectMentions(errorOf(hopperWith("frame_skip: 4", "frame_skip: 2.5", "type2")),
                 {"frame_skip", "expected an integer >= 1"});
  expectMentions(errorOf(hopperWith("joints: [rootz, rooty, thigh_joint, leg_joint, foot_joint]",
                                    "joints: rootz", "type3")),
                 {"observation[0].joints", "expected a list"});
  expectMentions(errorOf(hopperWith("{type: alive_bonus, weight: 1.0}",
                                    "{type: alive_bonus, weight: 1.0, nonterminal: maybe}", "type4")),
                 {"reward[2].nonterminal", "expected true or false"});
  expectMentions(errorOf(hopperWith("type: joint_velocity\n", "type: joint_speed\n", "type5")),
                 {"observation[1].type", "'joint_speed' is not one of: joint_position, joint_velocity"});
}

TEST(TaskFile, MissingRequiredKeysAreRefused) {
  std::string text = readFile(kTasks + "/cartpole.yaml");
  const std::string no_model = writeTemporary("no_model.yaml", replaced(text, "model: ../../urdf/cartpole.xml\n", ""));
  expectMentions(errorOf(no_model), {no_model, "model: missing (required)"});
  expectMentions(errorOf(hopperWith("{type: control_cost, weight: 1.0e-3}", "{type: control_cost}", "no_weight")),
                 {"reward[1].weight: missing (required)"});
  expectMentions(errorOf(hopperWith("- {type: joint_position, joints: [rootz], range: [0.7, .inf], unit: m}",
                                    "- {type: joint_position, joints: [rootz]}", "no_range")),
                 {"termination.healthy[0].range: missing (required)"});
}

TEST(TaskFile, UnknownKeysAreRefusedWithTheValidOnes) {
  expectMentions(errorOf(hopperWith("frame_skip: 4", "frame_skp: 4", "unknown1")),
                 {"frame_skp: unknown key", "frame_skip", "episode_limit"});
  expectMentions(errorOf(hopperWith("{type: control_cost, weight: 1.0e-3}",
                                    "{type: control_cost, weight: 1.0e-3, clip: 3}", "unknown2")),
                 {"reward[1].clip: unknown key; valid keys here: type, weight"});
}

TEST(TaskFile, BadRangesAndUnitsAreRefused) {
  expectMentions(errorOf(hopperWith("range: [-0.2, 0.2], unit: rad", "range: [0.2, -0.2], unit: rad", "range1")),
                 {"termination.healthy[1].range", "low must be < high"});
  expectMentions(errorOf(hopperWith("range: [-0.2, 0.2], unit: rad", "range: [-0.2], unit: rad", "range2")),
                 {"termination.healthy[1].range", "expected [low, high]"});
  expectMentions(errorOf(hopperWith("range: [0.7, .inf], unit: m", "range: [0.7, .inf], unit: deg", "unit1")),
                 {"termination.healthy[0].joints[0]", "unit 'deg' does not fit slide joint 'rootz'"});
  expectMentions(errorOf(hopperWith("range: [-0.2, 0.2], unit: rad", "range: [-0.2, 0.2], unit: furlong", "unit2")),
                 {"termination.healthy[1].unit", "'furlong' is not one of"});
  expectMentions(errorOf(hopperWith("episode_limit: 1000", "episode_limit: 0", "limit")),
                 {"episode_limit", "integer >= 1"});
}

TEST(TaskFile, NonFiniteNumbersAreRefused) {
  expectMentions(errorOf(hopperWith("{type: control_cost, weight: 1.0e-3}", "{type: control_cost, weight: .nan}", "nan")),
                 {"reward[1].weight", "NaN"});
  expectMentions(errorOf(hopperWith("{type: control_cost, weight: 1.0e-3}", "{type: control_cost, weight: .inf}", "inf")),
                 {"reward[1].weight", "must be finite"});
  expectMentions(errorOf(hopperWith("clip: 10", "clip: .nan", "nan_clip")), {"observation[1].clip", "NaN"});
  expectMentions(errorOf(hopperWith("scale: 5.0e-3}\n  velocity", "scale: -.inf}\n  velocity", "inf_scale")),
                 {"reset.position.scale", "must be finite"});
}

TEST(TaskFile, MissingModelFileIsRefusedBeforeLoading) {
  std::string text = readFile(kTasks + "/cartpole.yaml");
  const std::string file = writeTemporary("missing_model.yaml",
                                          replaced(text, "../../urdf/cartpole.xml", "models/none.xml"));
  expectMentions(errorOf(file), {file, "model: model file '", "models/none.xml' cannot be read",
                                 "relative to the task file's folder"});
  expectMentions(errorOf(writeTemporary("not_yaml.yaml", "name: [unclosed\n")), {"not valid YAML"});
  EXPECT_THROW(loadTaskFile("/nonexistent/task.yaml"), TaskFileError);
}

TEST(TaskFile, ATaskDefinitionParsesWithoutItsModel) {
  // A policy file carries the task file's text; a robot's computer has no urdf/ folder.
  const Task original = makeTask("hopper");
  EXPECT_EQ(original.source_text, readFile(kTasks + "/hopper.yaml"));
  EXPECT_THROW(parseTaskFile(original.source_text, "/robot/has/no/models/hopper.yaml"), TaskFileError);
  const Task task = parseTaskFile(original.source_text, "/robot/has/no/models/hopper.yaml", false);
  EXPECT_EQ(task.name, "hopper");
  EXPECT_EQ(task.actuators, original.actuators);
  const std::vector<std::string> joints = {"rootx", "rootz", "rooty", "thigh_joint", "leg_joint", "foot_joint"};
  Eigen::VectorXd pos(6), vel(6), a, b;
  pos << 3.0, 1.2, 0.1, -0.2, -0.3, 0.4;
  vel << 20.0, -30.0, 1.0, 2.0, -3.0, 9.5;
  task.observationFromJoints(joints, pos, vel, &a);
  original.observationFromJoints(joints, pos, vel, &b);
  EXPECT_EQ(a, b);
  Environment env([] {
    EnvironmentSettings s;
    s.task = "hopper";
    return s;
  }());
  EXPECT_EQ(env.actuatorGear(), Eigen::Vector3d(200.0, 200.0, 200.0));
}

TEST(TaskFile, TaskFileOverridesTheName) {
  EnvironmentSettings settings;
  settings.task = "hopper";
  settings.task_file = kTasks + "/cartpole.yaml";
  Environment env(settings);
  EXPECT_EQ(env.task().name, "cartpole");
  EXPECT_EQ(env.task().source_file, kTasks + "/cartpole.yaml");
}

// A floating box (free joint "root") with a hinged flap and a floor.
constexpr char kFloatingModel[] = R"(<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="base" pos="0 0 0.5">
      <freejoint name="root"/>
      <geom name="box" type="box" size="0.2 0.1 0.05" mass="2"/>
      <body name="flap" pos="0.25 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" range="-0.2 0.2" limited="true"/>
        <geom name="flap_geom" type="capsule" fromto="0 0 0 0.1 0 0" size="0.02" mass="0.1"/>
      </body>
    </body>
  </worldbody>
  <actuator><motor name="flap_motor" joint="hinge" gear="2" ctrllimited="true" ctrlrange="-1 1"/></actuator>
</mujoco>)";

constexpr char kFloatingTask[] = R"(name: floating_box
model: floating.xml
frame_skip: 2
episode_limit: 100
action:
  actuators: [flap_motor]
observation:
  - {type: base_height}
  - {type: base_orientation, form: quaternion}
  - {type: base_orientation, form: gravity}
  - {type: base_linear_velocity}
  - {type: base_angular_velocity}
  - {type: joint_position, joints: [hinge]}
  - {type: joint_velocity, joints: [hinge]}
  - {type: contact_force, bodies: [base], axes: [z]}
  - {type: base_tilt}
reward:
  - {type: forward_velocity, body: base, axis: x, weight: 2.0}
  - {type: alive_bonus, weight: 1.0}
termination:
  healthy:
    - {type: base_tilt, range: [-1, 45], unit: deg}
reset:
  position: {distribution: uniform, scale: 0.01}
  velocity: {distribution: normal, scale: 0.1}
)";

EnvironmentSettings floatingSettings(const std::string& task_text = kFloatingTask) {
  writeTemporary("floating.xml", kFloatingModel);
  EnvironmentSettings settings;
  settings.task_file = writeTemporary("floating_task.yaml", task_text);
  settings.seed = 5;
  return settings;
}

TEST(FloatingBase, OnlyOneDofJointsAreJointStatesAndAddressedByQposadr) {
  Environment env(floatingSettings());
  ASSERT_EQ(env.jointNames(), std::vector<std::string>{"hinge"});
  const mjModel* m = env.model();
  EXPECT_EQ(m->nq, 8);
  EXPECT_EQ(m->nv, 7);
  EXPECT_EQ(env.jointPositions()[0], env.data()->qpos[7]);
  EXPECT_EQ(env.jointVelocities()[0], env.data()->qvel[6]);
  EXPECT_EQ(env.jointDofs(), std::vector<int>{6});
  EXPECT_EQ(env.observationSize(), 1 + 4 + 3 + 3 + 3 + 1 + 1 + 1 + 1);
  // Reset noise on a quaternion keeps it a unit quaternion.
  for (int i = 0; i < 5; ++i) {
    env.reset();
    Eigen::Map<const Eigen::Vector4d> q(env.data()->qpos + 3);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
  }
}

TEST(FloatingBase, BaseQuantitiesAreInTheBaseFrame) {
  Environment env(floatingSettings());
  SimSnapshot state = env.snapshot();
  // Tilted 30 degrees about x, then 50 about z; moving and spinning.
  const double a = 30.0 * M_PI / 180.0, b = 50.0 * M_PI / 180.0;
  Eigen::Vector4d qx(std::cos(a / 2), std::sin(a / 2), 0, 0), qz(std::cos(b / 2), 0, 0, std::sin(b / 2));
  mjtNum q[4];
  mju_mulQuat(q, qz.data(), qx.data());
  const double qpos[8] = {0.3, -0.2, 0.9, q[0], q[1], q[2], q[3], 0.4};
  const double qvel[7] = {1.0, -2.0, 0.5, 0.3, -0.7, 1.1, 0.2};
  state.qpos.assign(qpos, qpos + 8);
  state.qvel.assign(qvel, qvel + 7);
  env.restore(state);
  const Eigen::VectorXd& obs = env.observation();
  EXPECT_EQ(obs[0], 0.9);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(obs[1 + i], q[i]);
  // MuJoCo's own velocity of the body frame, in the body frame (mj_objectVelocity of the
  // XBODY, local): rot then lin.
  mjtNum velocity[6];
  const int base = mj_name2id(env.model(), mjOBJ_BODY, "base");
  mj_objectVelocity(env.model(), env.data(), mjOBJ_XBODY, base, velocity, 1);
  const mjtNum* R = env.data()->xmat + 9 * base;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(obs[5 + i], -R[6 + i], 1e-12) << "gravity " << i;
    EXPECT_NEAR(obs[8 + i], velocity[3 + i], 1e-12) << "linear velocity " << i;
    EXPECT_NEAR(obs[11 + i], velocity[i], 1e-12) << "angular velocity " << i;
  }
  EXPECT_EQ(obs[14], 0.4);
  EXPECT_EQ(obs[15], 0.2);
  EXPECT_NEAR(obs[17], std::acos(R[8]), 1e-12);
  EXPECT_NEAR(obs[17], a, 1e-12);  // the z rotation does not tilt
  EXPECT_FALSE(env.isTerminal());   // 30 < 45 degrees

  // Past 45 degrees the episode terminates.
  const double c = 50.0 * M_PI / 180.0;
  state.qpos[3] = std::cos(c / 2);
  state.qpos[4] = std::sin(c / 2);
  state.qpos[5] = state.qpos[6] = 0.0;
  env.restore(state);
  EXPECT_TRUE(env.isTerminal());
}

TEST(FloatingBase, ContactForceOfARestingBodyCarriesItsWeight) {
  Environment env(floatingSettings());
  SimSnapshot state = env.snapshot();
  const double qpos[8] = {0, 0, 0.05, 1, 0, 0, 0, 0};
  state.qpos.assign(qpos, qpos + 8);
  state.qvel.assign(7, 0.0);
  env.restore(state);
  for (int i = 0; i < 300; ++i) env.stepControl(Eigen::VectorXd::Zero(1));
  const double weight = 2.1 * 9.81;  // box and flap, the flap resting on nothing
  // The base's own contacts carry the box; the flap's weight reaches it through the hinge.
  EXPECT_NEAR(env.observation()[16], weight, 0.05 * weight);
  EXPECT_GT(env.observation()[16], 0.0);  // pushed up, not down
}

TEST(FloatingBase, ForwardVelocityOfABodyAlongAnAxis) {
  // No gravity, no floor contact: the box glides at 1.5 m/s along x.
  std::string task = kFloatingTask;
  Environment env(floatingSettings(task));
  SimSnapshot state = env.snapshot();
  const double qpos[8] = {0, 0, 2.0, 1, 0, 0, 0, 0};
  const double qvel[7] = {1.5, 0, 0, 0, 0, 0, 0};
  state.qpos.assign(qpos, qpos + 8);
  state.qvel.assign(qvel, qvel + 7);
  env.restore(state);
  env.stepControl(Eigen::VectorXd::Zero(1));
  const StepResult r = env.stepControl(Eigen::VectorXd::Zero(1));
  // Gravity does not change x: 2 x 1.5 m/s + the alive bonus.
  EXPECT_NEAR(r.reward, 2.0 * 1.5 + 1.0, 1e-9);
}

TEST(FloatingBase, NormalResetNoiseHasItsScale) {
  Environment env(floatingSettings());
  double sum = 0.0, sum2 = 0.0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    env.reset();
    const double v = env.data()->qvel[0];
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / n, std = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.02);
  EXPECT_NEAR(std, 0.1, 0.01);
}

TEST(FloatingBase, BaseQuantitiesNeedAFreeJoint) {
  const std::string file = hopperWith("observation:\n", "observation:\n  - {type: base_height}\n", "no_base");
  expectMentions(errorOf(file), {"base_joint", "has 0 free joints"});
  const std::string named = hopperWith("frame_skip: 4", "frame_skip: 4\nbase_joint: rootz", "named_base");
  expectMentions(errorOf(named), {"base_joint", "'rootz' is not a free joint"});
  // A free joint where a 1-DOF joint is needed.
  writeTemporary("floating.xml", kFloatingModel);
  const std::string free_as_joint = writeTemporary(
      "free_as_joint.yaml", replaced(kFloatingTask, "joints: [hinge]}\n  - {type: joint_velocity",
                                     "joints: [root]}\n  - {type: joint_velocity"));
  expectMentions(errorOf(free_as_joint), {"observation[5].joints[0]", "'root' is a free joint, not a hinge or slide", "hinge"});
}

// Position mode: a pendulum driven through a gear-2 motor by the environment's PD law.
constexpr char kPendulumModel[] = R"(<mujoco>
  <option timestep="0.005"/>
  <worldbody>
    <body name="arm" pos="0 0 1">
      <joint name="shoulder" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.03" mass="1"/>
    </body>
  </worldbody>
  <actuator><motor name="shoulder_motor" joint="shoulder" gear="2" ctrllimited="true" ctrlrange="-3 3"/></actuator>
</mujoco>)";

constexpr char kPendulumTask[] = R"(model: pendulum.xml
frame_skip: 4
action:
  mode: position
  actuators:
    - {name: shoulder_motor, stiffness: 8.0, damping: 0.4, default: 0.2, scale: 0.5}
observation:
  - {type: joint_position, joints: [shoulder]}
  - {type: joint_velocity, joints: [shoulder]}
reward:
  - {type: control_cost, weight: 1.0}
)";

TEST(PositionMode, AppliedTorquesArePdAtEveryPhysicsStep) {
  const std::string model = writeTemporary("pendulum.xml", kPendulumModel);
  EnvironmentSettings settings;
  settings.task_file = writeTemporary("pendulum_task.yaml", kPendulumTask);
  Environment env(settings);
  EXPECT_EQ(env.controlLow()[0], -1.0);
  EXPECT_EQ(env.controlHigh()[0], 1.0);

  // The same model stepped by hand with the PD law before every mj_step.
  char error[256];
  mjModel* m = mj_loadXML(model.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
  mjData* d = mj_makeData(m);
  mju_copy(d->qpos, env.data()->qpos, m->nq);
  mju_copy(d->qvel, env.data()->qvel, m->nv);
  mj_forward(m, d);
  const double actions[] = {0.6, -0.3, 2.0, 0.0, -1.0};  // 2.0 is clamped to 1
  double checked = 0;
  for (const double a : actions) {
    const double target = 0.2 + 0.5 * std::clamp(a, -1.0, 1.0);
    double cost = 0.0;
    for (int k = 0; k < 4; ++k) {
      const double tau = 8.0 * (target - d->qpos[0]) - 0.4 * d->qvel[0];
      d->ctrl[0] = std::clamp(tau / 2.0, -3.0, 3.0);
      cost += d->ctrl[0] * d->ctrl[0];
      mj_step(m, d);
      // The applied joint torque is the PD torque (within the control range).
      if (std::abs(tau) < 6.0) {
        EXPECT_NEAR(d->qfrc_actuator[0], tau, 1e-12 * std::max(1.0, std::abs(tau)));
        ++checked;
      }
    }
    const StepResult r = env.step(Eigen::VectorXd::Constant(1, a));
    EXPECT_EQ(env.positionTargets()[0], target);
    EXPECT_EQ(env.data()->qpos[0], d->qpos[0]) << "action " << a;
    EXPECT_EQ(env.data()->qvel[0], d->qvel[0]) << "action " << a;
    EXPECT_EQ(env.data()->qfrc_actuator[0], d->qfrc_actuator[0]);
    EXPECT_NEAR(r.reward, -cost / 4.0, 1e-12);
  }
  EXPECT_GT(checked, 10);
  mj_deleteData(d);
  mj_deleteModel(m);
}

TEST(PositionMode, GainsAreRequiredAndChecked) {
  writeTemporary("pendulum.xml", kPendulumModel);
  expectMentions(errorOf(writeTemporary("pd1.yaml", replaced(kPendulumTask, "stiffness: 8.0, ", ""))),
                 {"action.actuators[0].stiffness: missing (required)"});
  expectMentions(errorOf(writeTemporary("pd2.yaml", replaced(kPendulumTask, "damping: 0.4", "damping: -0.4"))),
                 {"action.actuators[0].damping", "must be >= 0"});
  expectMentions(errorOf(writeTemporary("pd3.yaml", replaced(kPendulumTask,
                                                             "    - {name: shoulder_motor, stiffness: 8.0, damping: 0.4, default: 0.2, scale: 0.5}",
                                                             "    - shoulder_motor"))),
                 {"action.actuators[0]", "position mode needs a map"});
}

// A URDF with no actuators: the task file declares one.
constexpr char kArmUrdf[] = R"(<?xml version="1.0"?>
<robot name="arm">
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="upper">
    <inertial><origin xyz="0.25 0 0"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.05 0.05"/></geometry></collision>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="5"/>
  </joint>
</robot>)";

constexpr char kArmTask[] = R"(model: arm.urdf
frame_skip: 2
action:
  actuators:
    - {name: elbow_motor, joint: elbow, gear: 3.0, control_range: [-1, 1]}
observation:
  - {type: joint_position, joints: [elbow]}
  - {type: joint_velocity, joints: [elbow]}
reward:
  - {type: forward_velocity, joint: elbow, weight: 1.0}
)";

TEST(Urdf, DeclaredActuatorsAreAddedToTheModel) {
  writeTemporary("arm.urdf", kArmUrdf);
  EnvironmentSettings settings;
  settings.task_file = writeTemporary("arm_task.yaml", kArmTask);
  Environment env(settings);
  ASSERT_EQ(env.model()->nu, 1);
  EXPECT_EQ(env.actuatorNames(), std::vector<std::string>{"elbow_motor"});
  EXPECT_EQ(env.model()->actuator_gear[0], 3.0);
  EXPECT_EQ(env.controlLow()[0], -1.0);
  EXPECT_EQ(env.jointNames(), std::vector<std::string>{"elbow"});
  // Full control turns the elbow positively (gear x control = 3 N m on the joint).
  for (int i = 0; i < 20; ++i) env.step(Eigen::VectorXd::Constant(1, 5.0));
  EXPECT_EQ(env.control()[0], 1.0);
  EXPECT_NEAR(env.data()->qfrc_actuator[0], 3.0, 1e-12);
  EXPECT_GT(env.jointPositions()[0], 0.01);

  const std::string bad = writeTemporary("arm_bad.yaml", replaced(kArmTask, "joint: elbow,", "joint: wrist,"));
  expectMentions(errorOf(bad), {bad, "action.actuators[0].joint", "'wrist' is not a hinge or slide joint",
                                "its hinge and slide joints: elbow"});
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
