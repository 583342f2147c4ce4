// A URDF robot deployed in lockstep and simulated time: robots/cart_double_pendulum (its
// model a URDF, the cart's motor declared in the task file), the simulator running the
// task file and the controller given no model:
//  - deploy_urdf.test: policy_node given only ~policy (the recipe's model,
//    test::kAbsentModel, does not exist);
//  - deploy_urdf_message.test: policy_node given no policy file, task file or task folder,
//    following the /policy message this test publishes (its recipe alone deploys it);
//  - deploy_nodelet_urdf.test: deploy_nodelet.launch task_file:=..., the simulator and
//    the controller as nodelets of one manager.
// Every command is the policy's mean action at one of the simulator's joint states, and
// every step applies the command that answered the state before it: a joint state's
// effort on the slider is that command, from the first step on.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/SetBool.h>

#include "deploy_helpers.h"
#include "trpo_ros/ros/policy_conversions.h"
#include "trpo_ros/sim/task_file.h"

namespace trpo_ros {
namespace {

const std::string kTask =
    std::string(TRPO_SOURCE_DIR) + "/robots/cart_double_pendulum/cart_double_pendulum.yaml";

/// A freshly initialised policy (6 -> 16 tanh -> 1, seed 3, output scale 0.5 so that
/// actions are far from zero and some are clamped) with a non-trivial normaliser and the
/// recipe the learner writes, its model line naming a model that does not exist.
PolicyFileContents doublePendulumPolicy() {
  PolicyArchitecture a;
  a.hidden_sizes = {16};
  a.output_scale = 0.5;
  a.observation_clip = 5.0;
  PolicyFileContents c = test::freshTaskPolicy(kTask, a, /*seed=*/3, /*policy_version=*/1);
  test::spreadNormalizer(-0.1, 0.1, 0.2, 1.0, &c);
  c.recipe.task_definition = test::withAbsentModel(c.recipe.task_definition);
  return c;
}

bool near(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::abs(a[i] - b[i]) > 1e-9 * (1.0 + std::abs(b[i]))) return false;
  }
  return true;
}

/// Lockstep seen in joint states: the state after a step holds, as the slider's effort
/// (the actuator force, gear x ctrl), the command the step applied, which must be the
/// answer to the state before the step. An episode's first state has effort 0 (a reset
/// zeroes the command); a state offered again before any answer (the same stamp) was not
/// stepped from.
struct LockstepSteps {
  std::size_t steps = 0;           ///< steps seen, each applying the answer to the state before
  std::size_t episode_starts = 0;  ///< states with zero effort
  std::size_t wrong = 0;           ///< steps applying another command
  std::string first_wrong;         ///< the first of them, described
};

LockstepSteps lockstepSteps(const std::vector<sensor_msgs::JointState>& states,
                            const std::function<double(std::size_t)>& answer) {
  LockstepSteps seen;
  if (states.empty()) return seen;
  const auto& names = states[0].name;
  const std::size_t slider = std::find(names.begin(), names.end(), "slider") - names.begin();
  if (slider == names.size()) throw std::runtime_error("the joint states name no slider");
  for (std::size_t k = 0; k + 1 < states.size(); ++k) {
    if (states[k + 1].header.stamp == states[k].header.stamp) continue;
    const double effort = states[k + 1].effort[slider];
    if (effort == 0.0) {
      ++seen.episode_starts;
    } else if (std::abs(effort - answer(k)) <= 1e-9 * (1.0 + std::abs(answer(k)))) {
      ++seen.steps;
    } else if (seen.wrong++ == 0) {
      std::ostringstream what;
      what.precision(17);
      what << "the step after joint state " << k << " (stamp " << states[k].header.stamp.toSec()
           << ") applied " << effort << " N, not its answer " << answer(k) << " N";
      for (std::size_t j = k; j-- > 0 && j + 4 > k;) {
        if (std::abs(effort - answer(j)) <= 1e-9 * (1.0 + std::abs(answer(j)))) {
          what << " but the answer to the state " << k - j << " before";
          break;
        }
      }
      seen.first_wrong = what.str();
    }
  }
  return seen;
}

TEST(UrdfDeploy, EveryStepAppliesThePolicysCommandForTheStateBefore) {
  ros::NodeHandle node, private_node("~");
  std::string policy_file;
  const PolicyFileContents contents =
      private_node.getParam("policy", policy_file) ? loadPolicyFile(policy_file) : doublePendulumPolicy();
  ros::Publisher policy_publisher;
  if (private_node.param("publish_policy", false)) {
    policy_publisher = node.advertise<PolicyParams>("/policy", 1, /*latch=*/true);
    policy_publisher.publish(toMsg(contents));
  }
  StochasticPolicy policy = makePolicy(contents);
  const Task task = loadTaskFile(kTask);
  ASSERT_EQ(contents.recipe.actuator_joints, std::vector<std::string>{"slider"});
  const double gear = contents.recipe.actuator_gear[0];

  std::vector<sensor_msgs::JointState> states;
  std::vector<std::vector<double>> commands;
  std::string label;
  std::size_t returns = 0;
  auto state_subscriber = node.subscribe<sensor_msgs::JointState>(
      "/joint_states", 10000, [&](const sensor_msgs::JointState::ConstPtr& msg) { states.push_back(*msg); });
  auto command_subscriber = node.subscribe<std_msgs::Float64MultiArray>(
      "/command", 10000, [&](const std_msgs::Float64MultiArray::ConstPtr& msg) {
        if (states.empty()) return;  // answers a state published before this test listened
        commands.push_back(msg->data);
        label = msg->layout.dim.empty() ? "" : msg->layout.dim[0].label;
      });
  auto return_subscriber = node.subscribe<std_msgs::Float64>(
      "/simulator/episode_return", 1000, [&](const std_msgs::Float64::ConstPtr&) { ++returns; });
  ASSERT_TRUE(test::spinUntil([&] { return states.size() >= 400 && commands.size() >= 400; }, 90.0))
      << states.size() << " joint states, " << commands.size() << " commands";
  ros::ServiceClient pause = node.serviceClient<std_srvs::SetBool>("/simulator/pause");
  std_srvs::SetBool pause_call;
  pause_call.request.data = true;
  ASSERT_TRUE(pause.call(pause_call));
  // Paused: the last state's command may still be on its way. Quiet for 0.5 s.
  for (std::size_t seen = 0; seen != states.size() + commands.size() + returns;) {
    seen = states.size() + commands.size() + returns;
    test::spinFor(0.5);
  }

  // gear x clamp(mean action) at each state: the command that must answer it.
  std::vector<std::vector<double>> expected;
  Eigen::VectorXd observation, action(1);
  for (const sensor_msgs::JointState& s : states) {
    const auto n = static_cast<Eigen::Index>(s.name.size());
    task.observationFromJoints(s.name, Eigen::Map<const Eigen::VectorXd>(s.position.data(), n),
                               Eigen::Map<const Eigen::VectorXd>(s.velocity.data(), n), &observation);
    policy.meanAction(observation, action);
    expected.push_back({gear * std::min(contents.action_high[0], std::max(contents.action_low[0], action[0]))});
  }

  // Every command answers a state: from the first that answers a state seen here on (the
  // first one or two after the first state may answer the states before it, which this
  // test's /joint_states connection was too late for). A zero is the watchdog's, before
  // the first state.
  const auto answers = [&](const std::vector<double>& command) {
    return std::any_of(expected.begin(), expected.end(),
                       [&](const std::vector<double>& e) { return near(command, e); });
  };
  const auto isZero = [](const std::vector<double>& c) {
    return std::all_of(c.begin(), c.end(), [](double x) { return x == 0.0; });
  };
  std::size_t first = 0;
  while (first < commands.size() && (isZero(commands[first]) || !answers(commands[first]))) ++first;
  std::size_t unseen = 0;
  for (std::size_t i = 0; i < first; ++i) unseen += !isZero(commands[i]);
  EXPECT_LE(unseen, 2u) << "the first commands answer no joint state seen here";
  std::size_t answering = 0, unanswering = 0, first_unanswering = 0;
  for (std::size_t i = first; i < commands.size(); ++i) {
    if (isZero(commands[i])) continue;
    if (answers(commands[i])) {
      ++answering;
    } else if (unanswering++ == 0) {
      first_unanswering = i;
    }
  }
  EXPECT_EQ(unanswering, 0u) << "command " << first_unanswering << " and " << unanswering - 1
                             << " more are the policy's at none of the " << states.size() << " joint states";
  EXPECT_GE(answering, 350u);
  EXPECT_EQ(label, "cart_motor");

  const LockstepSteps lockstep = lockstepSteps(states, [&](std::size_t k) { return expected[k][0]; });
  EXPECT_EQ(lockstep.wrong, 0u) << lockstep.first_wrong;
  EXPECT_GE(lockstep.steps, 300u);
  // Each episode start follows an episode end (+1: the test may see a start whose end it
  // connected too late to hear).
  EXPECT_LE(lockstep.episode_starts, returns + 1) << "steps applied zero effort";
  std::printf("%zu joint states, %zu commands answering them, %zu steps each applying the command "
              "for the state before, %zu episode starts, %zu episodes ended\n",
              states.size(), answering, lockstep.steps, lockstep.episode_starts, returns);
}

// lockstep_slow_controller.test: this test is the controller, and for its first second it
// answers each state 0.25 s after receiving it (a controller still starting), longer than
// the simulator's 0.1 s between offers of the initial state while nobody listens. Every
// step still applies the answer to the state before it: once an offer reached a listener,
// the simulator offers the state again only when its answer is overdue, so no second
// answer to it is on its way when the first step's state is published.
TEST(Lockstep, ASlowFirstAnswerLeavesNoCommandLate) {
  ros::NodeHandle node;
  std::deque<std::pair<sensor_msgs::JointState, ros::WallTime>> pending;  // state, received
  std::vector<sensor_msgs::JointState> states;
  auto state_subscriber = node.subscribe<sensor_msgs::JointState>(
      "/joint_states", 1000, [&](const sensor_msgs::JointState::ConstPtr& msg) {
        pending.emplace_back(*msg, ros::WallTime::now());
        states.push_back(*msg);
      });
  ros::Publisher command_publisher = node.advertise<std_msgs::Float64MultiArray>("/command", 100);
  // The effort (N) answering a state names it: 1 + its step number modulo 40 (gear 50 N:
  // inside the control range).
  const auto answer = [](const sensor_msgs::JointState& s) {
    return 1.0 + std::fmod(std::round(s.header.stamp.toSec() / 0.02), 40.0);
  };
  ros::WallTime start;
  std::size_t answered = 0;
  const auto answerDue = [&] {  // in order, as policy_node answers
    for (; !pending.empty(); pending.pop_front(), ++answered) {
      const ros::WallTime received = pending.front().second;
      if (start.isZero()) start = received;
      const double latency = (received - start).toSec() < 1.0 ? 0.25 : 0.0;
      if ((ros::WallTime::now() - received).toSec() < latency) return;
      std_msgs::Float64MultiArray command;
      command.data = {answer(pending.front().first)};
      command_publisher.publish(command);
    }
  };
  ASSERT_TRUE(test::spinUntil(
      [&] {
        answerDue();
        return answered >= 150;
      },
      60.0))
      << answered << " states answered";
  const LockstepSteps lockstep = lockstepSteps(states, [&](std::size_t k) { return answer(states[k]); });
  EXPECT_EQ(lockstep.wrong, 0u) << lockstep.first_wrong;
  EXPECT_GE(lockstep.steps, 100u);
  std::printf("%zu steps each applying the answer to the state before, %zu applying another\n",
              lockstep.steps, lockstep.wrong);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  return trpo_ros::test::testMain(argc, argv, "deploy_urdf_test",
                                  {{"--write-double-pendulum-policy", trpo_ros::doublePendulumPolicy}});
}
