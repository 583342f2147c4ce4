// Deploying from the policy file alone, and a floating base's state from standard
// messages. Every policy_node here is given only ~policy (no task file, task directory
// or model; the recipe's model path, test::kAbsentModel, does not exist):
//  - deploy_file_only.test (DeployFromFileAlone): a cart-pole controller balances its
//    simulator through whole episodes;
//  - base_state_deploy.test (FloatingBaseDeploy): /controller, an ant (free-joint base)
//    controller, reads /joint_states and the simulator's /odom; its command equals the
//    in-process policy's at the simulator's own observation, and the simulator applies
//    it; /odom and /imu follow the Environment's conventions. /guarded_controller, fed by
//    this test: a NaN Odometry is rejected naming the field, a stale one makes joint
//    states refused (then zero effort), and the node recovers. /message_controller, given
//    no policy file at all, follows /message/policy: the message's recipe alone deploys
//    it. q and -q give the same command.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <mujoco/mujoco.h>
#include <nav_msgs/Odometry.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/SetBool.h>
#include <trpo_ros/GetState.h>
#include <trpo_ros/Step.h>

#include "deploy_helpers.h"
#include "trpo_ros/ros/base_state.h"
#include "trpo_ros/ros/policy_conversions.h"
#include "trpo_ros/ros/sim_state_conversions.h"
#include "trpo_ros/sim/base_orientation.h"
#include "trpo_ros/sim/environment.h"

namespace trpo_ros {
namespace {

const std::string kAntTask = std::string(TRPO_SOURCE_DIR) + "/robots/ant/ant.yaml";
const std::string kCartpoleTask = std::string(TRPO_SOURCE_DIR) + "/config/tasks/cartpole.yaml";

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// `text` (a task file beside robots/ant/ant.xml) written next to the ant's model.
std::string writeTemporaryTask(const std::string& text) {
  const std::string path = "/tmp/trpo_base_state_ant_" + std::to_string(getpid()) + ".yaml";
  std::string resolved = text;
  const std::string model = "\nmodel: ant.xml";
  resolved.replace(resolved.find(model), model.size(),
                   "\nmodel: " + std::string(TRPO_SOURCE_DIR) + "/robots/ant/ant.xml");
  std::ofstream(path) << resolved;
  return path;
}

/// The recipe the learner writes (learner_ros.cpp), with the model line replaced.
void fillRecipe(const std::string& task_file, PolicyFileContents* c) {
  EnvironmentSettings settings;
  settings.task_file = task_file;
  const Environment environment(settings);
  c->recipe.task_definition = test::withAbsentModel(readText(task_file));
  c->recipe.actuator_names = environment.task().actuators;
  c->recipe.actuator_gear = environment.actuatorGear();
  c->recipe.control_period = environment.dt();
  c->recipe.actuator_joints = environment.actuatorJoints();
}

/// A freshly initialised ant policy (27 -> 16 tanh -> 8, seed 3, output scale 1 so that
/// actions are far from zero) with a non-trivial normaliser and the recipe the learner
/// writes, its model line naming a model that does not exist.
PolicyFileContents antPolicy() {
  PolicyArchitecture a;
  a.hidden_sizes = {16};
  a.initial_log_std = -1.0;
  a.output_scale = 1.0;
  a.observation_clip = 5.0;
  PolicyFileContents c = test::freshTaskPolicy(kAntTask, a, /*seed=*/3, /*policy_version=*/1);
  test::spreadNormalizer(-0.2, 0.3, 0.5, 2.0, &c);
  c.recipe.task_definition = test::withAbsentModel(c.recipe.task_definition);
  return c;
}

PolicyFileContents cartpolePolicy() {
  PolicyFileContents c = test::balancingCartpolePolicy();
  fillRecipe(kCartpoleTask, &c);
  return c;
}

Environment makeAnt() {
  EnvironmentSettings settings;
  settings.task_file = kAntTask;
  return Environment(settings);
}

/// gear x clamp(mean action) at `observation`: the effort command the node must send.
std::vector<double> expectedCommand(StochasticPolicy& policy, const PolicyFileContents& c,
                                    const Eigen::VectorXd& observation) {
  Eigen::VectorXd action(policy.actionSize());
  policy.meanAction(observation, action);
  std::vector<double> command;
  for (Eigen::Index a = 0; a < action.size(); ++a) {
    const double control = std::min(c.action_high[a], std::max(c.action_low[a], action[a]));
    command.push_back(c.recipe.actuator_gear[a] * control);
  }
  return command;
}

bool isZero(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return x == 0.0; });
}

void expectNear(const std::vector<double>& got, const std::vector<double>& expected,
                const std::string& what) {
  ASSERT_EQ(got.size(), expected.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i], expected[i], 1e-9 * (1.0 + std::abs(expected[i]))) << what << " [" << i << "]";
  }
}

TEST(DeployFromFileAlone, CartpoleControllerBalancesWithoutAModel) {
  ros::NodeHandle node;
  std::vector<double> returns;
  auto subscriber = node.subscribe<std_msgs::Float64>(
      "/simulator/episode_return", 10,
      [&](const std_msgs::Float64::ConstPtr& msg) { returns.push_back(msg->data); });
  // Zero force drops the pole after about 30 steps; the policy balances through the
  // 500-step limit.
  ASSERT_TRUE(test::spinUntil([&] { return returns.size() >= 2; }, 90.0))
      << "no two cart-pole episodes ended";
  EXPECT_DOUBLE_EQ(returns[0], 500.0);
  EXPECT_DOUBLE_EQ(returns[1], 500.0);
}

TEST(FloatingBaseDeploy, CommandIsThePolicyAtTheSimulatorsObservation) {
  ros::NodeHandle node;
  std::string policy_file;
  ASSERT_TRUE(ros::NodeHandle("~").getParam("policy", policy_file));
  const PolicyFileContents contents = loadPolicyFile(policy_file);
  StochasticPolicy policy = makePolicy(contents);
  Environment environment = makeAnt();

  std::vector<std::vector<double>> commands;
  std::vector<nav_msgs::Odometry> odometry;
  std::vector<sensor_msgs::Imu> imu;
  std::vector<std::string> labels;
  auto command_subscriber = node.subscribe<std_msgs::Float64MultiArray>(
      "/command", 100, [&](const std_msgs::Float64MultiArray::ConstPtr& msg) {
        if (isZero(msg->data)) return;  // the watchdog's, before the first state
        commands.push_back(msg->data);
        labels.push_back(msg->layout.dim.empty() ? "" : msg->layout.dim[0].label);
      });
  std::vector<std::vector<double>> imu_commands;  // /imu_controller: orientation from /imu
  auto imu_command_subscriber = node.subscribe<std_msgs::Float64MultiArray>(
      "/imu_controller/command", 100, [&](const std_msgs::Float64MultiArray::ConstPtr& msg) {
        if (!isZero(msg->data)) imu_commands.push_back(msg->data);
      });
  auto odometry_subscriber = node.subscribe<nav_msgs::Odometry>(
      "/odom", 100, [&](const nav_msgs::Odometry::ConstPtr& msg) { odometry.push_back(*msg); });
  auto imu_subscriber = node.subscribe<sensor_msgs::Imu>(
      "/imu", 100, [&](const sensor_msgs::Imu::ConstPtr& msg) { imu.push_back(*msg); });
  ASSERT_TRUE(ros::service::waitForService("/simulator/step", ros::Duration(30.0)));
  ros::ServiceClient step = node.serviceClient<Step>("/simulator/step");
  ASSERT_TRUE(test::spinUntilConnected(
      {}, {command_subscriber, imu_command_subscriber, odometry_subscriber, imu_subscriber}, 30.0));
  // The controller's own connections to /joint_states and /odom.
  test::spinFor(1.0);

  std::vector<SimSnapshot> states;
  const int steps = 12;
  for (int k = 0; k < steps; ++k) {
    const std::size_t before = commands.size();
    const std::size_t imu_before = imu_commands.size();
    Step call;
    call.request.steps = 1;
    ASSERT_TRUE(step.call(call)) << "step " << k;
    states.push_back(fromMsg(call.response.state));
    ASSERT_TRUE(test::spinUntil([&] { return commands.size() > before; }, 10.0))
        << "no command answered the state of step " << k;
    ASSERT_EQ(commands.size(), before + 1) << "step " << k;
    ASSERT_TRUE(test::spinUntil([&] { return imu_commands.size() > imu_before; }, 10.0))
        << "/imu_controller answered no state of step " << k;
    // The state stepping k + 1 applies this command: the next control instant is one
    // control period (0.05 s) later.
    test::spinFor(0.08);

    environment.restore(states.back());
    expectNear(commands.back(), expectedCommand(policy, contents, environment.observation()),
               "command after step " + std::to_string(k));
    expectNear(imu_commands.back(), expectedCommand(policy, contents, environment.observation()),
               "/imu_controller's command after step " + std::to_string(k));
    EXPECT_EQ(labels.back(), "hip_4_motor,ankle_4_motor,hip_1_motor,ankle_1_motor,hip_2_motor,"
                             "ankle_2_motor,hip_3_motor,ankle_3_motor");
    if (k > 0) {
      // The simulator applied the previous command (efforts / gear 150, clamped).
      const std::vector<double>& previous = commands[commands.size() - 2];
      ASSERT_EQ(states.back().ctrl.size(), previous.size());
      for (std::size_t a = 0; a < previous.size(); ++a) {
        EXPECT_NEAR(states.back().ctrl[a], previous[a] / 150.0, 1e-12) << "step " << k << " ctrl " << a;
      }
    }
    // The base-state messages of this state equal the Environment's inputs bit for bit
    // (the restore keeps the quaternion as saved, which MuJoCo would normalise).
    ASSERT_TRUE(test::spinUntil([&] { return !odometry.empty() && !imu.empty(); }, 5.0));
    const nav_msgs::Odometry& o = odometry.back();
    const TaskInputs& in = environment.inputs();
    EXPECT_EQ(o.header.frame_id, "odom");
    EXPECT_EQ(o.child_frame_id, "torso");
    EXPECT_EQ(o.pose.pose.position.z, in.base_height);
    EXPECT_EQ(o.pose.pose.orientation.w, in.base_qpos_quaternion[0]);
    EXPECT_EQ(o.pose.pose.orientation.x, in.base_qpos_quaternion[1]);
    EXPECT_EQ(o.pose.pose.orientation.y, in.base_qpos_quaternion[2]);
    EXPECT_EQ(o.pose.pose.orientation.z, in.base_qpos_quaternion[3]);
    EXPECT_EQ(o.twist.twist.linear.x, in.base_linear_velocity[0]);
    EXPECT_EQ(o.twist.twist.linear.y, in.base_linear_velocity[1]);
    EXPECT_EQ(o.twist.twist.linear.z, in.base_linear_velocity[2]);
    EXPECT_EQ(o.twist.twist.angular.x, in.base_angular_velocity[0]);
    EXPECT_EQ(o.twist.twist.angular.y, in.base_angular_velocity[1]);
    EXPECT_EQ(o.twist.twist.angular.z, in.base_angular_velocity[2]);
    const sensor_msgs::Imu& u = imu.back();
    EXPECT_EQ(u.header.frame_id, "torso");
    EXPECT_EQ(u.orientation.w, in.base_qpos_quaternion[0]);
    EXPECT_EQ(u.angular_velocity.z, in.base_angular_velocity[2]);
    // Specific force: R^T (a - g), a = the world velocity change over the step / dt.
    if (k > 0 && states.back().episode_step == states[states.size() - 2].episode_step + 1) {
      const std::vector<double>& v0 = states[states.size() - 2].qvel;
      const std::vector<double>& v1 = states.back().qvel;
      mjtNum rotation[9];
      const mjtNum q[4] = {in.base_qpos_quaternion[0], in.base_qpos_quaternion[1], in.base_qpos_quaternion[2],
                           in.base_qpos_quaternion[3]};
      mju_quat2Mat(rotation, q);
      const double* g = environment.model()->opt.gravity;
      const double a[3] = {(v1[0] - v0[0]) / environment.dt() - g[0],
                           (v1[1] - v0[1]) / environment.dt() - g[1],
                           (v1[2] - v0[2]) / environment.dt() - environment.model()->opt.gravity[2]};
      const double expected_z = rotation[2] * a[0] + rotation[5] * a[1] + rotation[8] * a[2];
      EXPECT_NEAR(u.linear_acceleration.z, expected_z, 1e-9 * (1.0 + std::abs(expected_z)));
    }
  }
  std::printf("ant: %d steps, every command equals the in-process policy at the simulator's "
              "observation; odometry frames %s -> %s\n",
              steps, odometry.back().header.frame_id.c_str(), odometry.back().child_frame_id.c_str());
}

/// The ant's Odometry and JointState at the environment's state, stamped `stamp`.
void antMessages(const Environment& environment, const ros::Time& stamp, nav_msgs::Odometry* odometry,
                 sensor_msgs::JointState* joints) {
  BaseStateFrames frames;
  frames.base = "torso";
  odometryFromSimulation(environment.model(), environment.data(), environment.baseJoint(), frames,
                         odometry);
  odometry->header.stamp = stamp;
  joints->header.stamp = stamp;
  joints->name = environment.jointNames();
  const auto& p = environment.jointPositions();
  const auto& v = environment.jointVelocities();
  joints->position.assign(p.data(), p.data() + p.size());
  joints->velocity.assign(v.data(), v.data() + v.size());
}

/// Publishes the ant's Odometry and JointState at the environment's state, stamped now.
void publishAntState(const Environment& environment, const ros::Publisher& odometry_publisher,
                     const ros::Publisher& joint_publisher) {
  nav_msgs::Odometry odometry;
  sensor_msgs::JointState joints;
  antMessages(environment, ros::Time::now(), &odometry, &joints);
  odometry_publisher.publish(odometry);
  joint_publisher.publish(joints);
}

/// publishAntState every 0.1 s, while spinning, until `answered()` or `timeout` wall
/// seconds; returns answered().
bool publishAntStateUntil(const std::function<bool()>& answered, double timeout, const Environment& environment,
                          const ros::Publisher& odometry_publisher, const ros::Publisher& joint_publisher) {
  return test::spinUntil(
      [&] {
        if (!answered()) publishAntState(environment, odometry_publisher, joint_publisher);
        test::spinFor(0.1);
        return answered();
      },
      timeout);
}

/// True if one of `commands` is `expected` (each entry to 1e-9 relative).
bool anyNear(const std::vector<std::vector<double>>& commands, const std::vector<double>& expected) {
  return std::any_of(commands.begin(), commands.end(), [&](const std::vector<double>& c) {
    if (c.size() != expected.size()) return false;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (std::abs(c[i] - expected[i]) > 1e-9 * (1.0 + std::abs(expected[i]))) return false;
    }
    return true;
  });
}

TEST(FloatingBaseDeploy, BadOrStaleOdometryIsRefusedAndTheNodeRecovers) {
  ros::NodeHandle node;
  test::LogCollector logs(node);
  std::string policy_file;
  ASSERT_TRUE(ros::NodeHandle("~").getParam("policy", policy_file));
  const PolicyFileContents contents = loadPolicyFile(policy_file);
  StochasticPolicy policy = makePolicy(contents);
  Environment environment = makeAnt();
  environment.reset();
  environment.step(Eigen::VectorXd::Constant(8, 0.3));  // a moving state

  std::string base_diagnostic;  // the guarded controller's "base state" on /diagnostics
  auto diagnostics = node.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
        for (const auto& status : msg->status) {
          if (status.name.rfind("guarded_controller", 0) != 0) continue;
          for (const auto& entry : status.values) {
            if (entry.key == "base state") base_diagnostic = entry.value;
          }
        }
      });
  std::vector<std::vector<double>> commands;
  auto command_subscriber = node.subscribe<std_msgs::Float64MultiArray>(
      "/guarded/command", 100,
      [&](const std_msgs::Float64MultiArray::ConstPtr& msg) { commands.push_back(msg->data); });
  ros::Publisher odometry_publisher = node.advertise<nav_msgs::Odometry>("/guarded/odom", 10);
  ros::Publisher joint_publisher = node.advertise<sensor_msgs::JointState>("/guarded/joint_states", 10);
  ASSERT_TRUE(test::spinUntilConnected({odometry_publisher, joint_publisher},
                                       {command_subscriber, logs.subscriber()}, 30.0));
  const std::vector<double> expected = expectedCommand(policy, contents, environment.observation());
  const auto answered = [&] { return anyNear(commands, expected); };

  // 1. A good pair is answered with the policy's command at the Environment's observation.
  ASSERT_TRUE(publishAntStateUntil(answered, 20.0, environment, odometry_publisher, joint_publisher))
      << "the guarded controller never answered a good joint state + odometry";

  // 2. A NaN in the odometry: rejected, naming the field.
  nav_msgs::Odometry odometry;
  sensor_msgs::JointState joints;
  antMessages(environment, ros::Time::now(), &odometry, &joints);
  odometry.twist.twist.linear.y = std::nan("");
  odometry_publisher.publish(odometry);
  EXPECT_TRUE(test::spinUntil(
      [&] {
        return logs.has("/guarded_controller", rosgraph_msgs::Log::ERROR,
                        {"nav_msgs/Odometry on /guarded/odom rejected", "twist.twist.linear.y is not finite"});
      },
      10.0))
      << "no error naming the non-finite odometry field";

  // 3. No good odometry for longer than watchdog_timeout (0.5 s): joint states are refused
  // with the reason, and the watchdog commands zero effort.
  test::spinFor(1.0);
  commands.clear();
  antMessages(environment, ros::Time::now(), &odometry, &joints);
  joint_publisher.publish(joints);
  EXPECT_TRUE(test::spinUntil(
      [&] {
        return logs.has("/guarded_controller", rosgraph_msgs::Log::ERROR,
                        {"joint state not used", "base state stale", "nav_msgs/Odometry on /guarded/odom"});
      },
      10.0))
      << "no error saying the odometry is stale";
  ASSERT_TRUE(test::spinUntil([&] { return !commands.empty(); }, 10.0));
  for (const std::vector<double>& c : commands) EXPECT_TRUE(isZero(c)) << "a command from stale state";
  EXPECT_TRUE(test::spinUntil(
      [&] { return base_diagnostic.find("base state stale") != std::string::npos; }, 10.0))
      << "/diagnostics 'base state': '" << base_diagnostic << "'";

  // 4. The node kept running: good odometry again, commands again.
  commands.clear();
  EXPECT_TRUE(publishAntStateUntil(answered, 20.0, environment, odometry_publisher, joint_publisher))
      << "the guarded controller did not recover";
  EXPECT_TRUE(test::spinUntil(
      [&] {
        publishAntState(environment, odometry_publisher, joint_publisher);  // fresh while /diagnostics reports
        test::spinFor(0.1);
        return base_diagnostic == "ok";
      },
      10.0))
      << "/diagnostics 'base state': '" << base_diagnostic << "'";
}

// A controller given no policy file, no task file and no model follows /policy: the
// message carries the recipe (its task definition names a model that does not exist), so
// the controller runs it as it runs the file, and answers with the same commands.
TEST(FloatingBaseDeploy, PolicyMessageAloneDeploysWithoutAModel) {
  ros::NodeHandle node;
  const PolicyFileContents contents = antPolicy();
  StochasticPolicy policy = makePolicy(contents);
  Environment environment = makeAnt();
  environment.reset();
  environment.step(Eigen::VectorXd::Constant(8, -0.2));
  std::vector<std::vector<double>> commands;
  auto command_subscriber = node.subscribe<std_msgs::Float64MultiArray>(
      "/message/command", 100,
      [&](const std_msgs::Float64MultiArray::ConstPtr& msg) { commands.push_back(msg->data); });
  ros::Publisher policy_publisher = node.advertise<PolicyParams>("/message/policy", 1, true);
  ros::Publisher odometry_publisher = node.advertise<nav_msgs::Odometry>("/message/odom", 10);
  ros::Publisher joint_publisher = node.advertise<sensor_msgs::JointState>("/message/joint_states", 10);
  policy_publisher.publish(toMsg(contents));
  ASSERT_TRUE(test::spinUntilConnected({policy_publisher, odometry_publisher, joint_publisher},
                                       {command_subscriber}, 30.0));
  const std::vector<double> expected = expectedCommand(policy, contents, environment.observation());
  EXPECT_TRUE(publishAntStateUntil([&] { return anyNear(commands, expected); }, 30.0, environment,
                                   odometry_publisher, joint_publisher))
      << "the controller following /policy never answered with the policy's command ("
      << commands.size() << " commands)";
}

// q and -q are one rotation: an estimator may report either, and the command must not
// change. The canonical sign (canonicalQuaternion) is taken at both ends: the
// Environment's observation and the controller's (setBaseOrientation).
TEST(FloatingBaseDeploy, QuaternionSignDoesNotChangeTheCommand) {
  std::string text = readText(kAntTask);
  const std::string gravity = "form: gravity";
  ASSERT_NE(text.find(gravity), std::string::npos);
  text.replace(text.find(gravity), gravity.size(), "form: quaternion");
  const Task task = parseTaskFile(text, "(test)/ant.yaml", /*require_model=*/false);
  PolicyArchitecture a;
  a.distribution = "gaussian";
  a.observation_size = task.observationSize();
  a.action_size = task.controlSize();
  a.hidden_sizes = {16};
  a.output_scale = 1.0;
  StochasticPolicy policy(a, 5);
  const JointBinding binding = task.bind({"hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3", "hip_4", "ankle_4"});
  const Eigen::VectorXd joints = Eigen::VectorXd::LinSpaced(8, -0.4, 0.5);
  TaskInputs plus, minus;
  plus.joint_positions = minus.joint_positions = joints.data();
  plus.joint_velocities = minus.joint_velocities = joints.data();
  const Eigen::Vector4d q = Eigen::Vector4d(-0.3, 0.5, -0.1, 0.8).normalized();  // w < 0
  setBaseOrientation(q, &plus);
  setBaseOrientation(-q, &minus);
  EXPECT_EQ(plus.base_quaternion, minus.base_quaternion);
  EXPECT_GT(plus.base_quaternion[0], 0.0);
  Eigen::VectorXd observation_plus(task.observationSize()), observation_minus(task.observationSize());
  task.observe(binding, plus, observation_plus);
  task.observe(binding, minus, observation_minus);
  EXPECT_EQ(observation_plus, observation_minus);
  Eigen::VectorXd action_plus(8), action_minus(8);
  policy.meanAction(observation_plus, action_plus);
  policy.meanAction(observation_minus, action_minus);
  EXPECT_EQ(action_plus, action_minus);

  // The Environment: the same state with its qpos quaternion negated observes the same.
  EnvironmentSettings settings;
  settings.task_file = writeTemporaryTask(text);
  Environment environment(settings);
  environment.step(Eigen::VectorXd::Constant(8, 0.3));
  SimSnapshot state = environment.snapshot();
  const Eigen::VectorXd before = environment.observation();
  for (int i = 3; i < 7; ++i) state.qpos[static_cast<std::size_t>(i)] *= -1.0;
  environment.restore(state);
  EXPECT_EQ(environment.observation(), before);
}

// deploy_nodelet_ant.test: deploy_nodelet.launch task_file:=robots/ant/ant.yaml, the
// simulator and the controller as nodelets of one manager, in lockstep. Paused, the
// controller's last command is the policy's at the simulator's own state, and the
// simulator applied the command before it.
TEST(NodeletAntDeploy, CommandIsThePolicyAtTheSimulatorsState) {
  ros::NodeHandle node;
  std::string policy_file;
  ASSERT_TRUE(ros::NodeHandle("~").getParam("policy", policy_file));
  const PolicyFileContents contents = loadPolicyFile(policy_file);
  StochasticPolicy policy = makePolicy(contents);
  std::vector<std::vector<double>> commands;
  std::vector<std::string> labels;
  std::size_t states = 0;
  auto command_subscriber = node.subscribe<std_msgs::Float64MultiArray>(
      "/command", 1000, [&](const std_msgs::Float64MultiArray::ConstPtr& msg) {
        commands.push_back(msg->data);
        labels.clear();
        for (const auto& dim : msg->layout.dim) labels.push_back(dim.label);
      });
  auto state_subscriber = node.subscribe<sensor_msgs::JointState>(
      "/joint_states", 1000, [&](const sensor_msgs::JointState::ConstPtr&) { ++states; });
  ASSERT_TRUE(test::spinUntil([&] { return commands.size() >= 40 && states >= 40; }, 60.0))
      << commands.size() << " commands, " << states << " joint states";
  ros::ServiceClient pause = node.serviceClient<std_srvs::SetBool>("/simulator/pause");
  ros::ServiceClient get_state = node.serviceClient<GetState>("/simulator/get_state");
  std_srvs::SetBool pause_call;
  pause_call.request.data = true;
  ASSERT_TRUE(pause.call(pause_call));
  for (std::size_t seen = 0; seen != commands.size() + states;) {  // quiet for 0.5 s
    seen = commands.size() + states;
    test::spinFor(0.5);
  }
  GetState state_call;
  ASSERT_TRUE(get_state.call(state_call));
  Environment environment = makeAnt();
  environment.restore(fromMsg(state_call.response.state));
  const std::vector<double> expected = expectedCommand(policy, contents, environment.observation());
  const auto near = [](const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (std::abs(a[i] - b[i]) > 1e-9 * (1.0 + std::abs(b[i]))) return false;
    }
    return true;
  };
  ASSERT_GE(commands.size(), 2u);
  EXPECT_TRUE(near(commands.back(), expected)) << "the last command is not the policy's at the paused state";
  // The state's ctrl is the command before it, over the gear of 150 (clamped to [-1, 1]).
  const std::vector<double>& previous = commands[commands.size() - 2];
  ASSERT_EQ(state_call.response.state.ctrl.size(), previous.size());
  for (std::size_t a = 0; a < previous.size(); ++a) {
    EXPECT_NEAR(state_call.response.state.ctrl[a], previous[a] / 150.0, 1e-12) << "actuator " << a;
  }
  std::string actuators;  // the layout names the actuators (command_units.h)
  for (const std::string& name : environment.task().actuators) actuators += (actuators.empty() ? "" : ",") + name;
  EXPECT_EQ(labels, std::vector<std::string>{actuators});
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  return trpo_ros::test::testMain(argc, argv, "base_state_test",
                                  {{"--write-ant-policy", trpo_ros::antPolicy},
                                   {"--write-cartpole-policy", trpo_ros::cartpolePolicy}});
}
