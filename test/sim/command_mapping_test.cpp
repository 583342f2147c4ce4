// The control <-> command mapping (command_mapping.h): position targets from PD gains
// with the action clamped to [-1, 1], the inverse the simulator applies, a scale that
// cannot be inverted refused, and the environment's PD targets being the mapping's.
#include "trpo_ros/sim/command_mapping.h"

#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "trpo_ros/sim/environment.h"

namespace trpo_ros {
namespace {

std::vector<PdGains> twoJoints() {
  PdGains a, b;
  a.default_position = 0.5;
  a.scale = 0.25;
  b.default_position = -1.0;
  b.scale = 2.0;
  return {a, b};
}

TEST(CommandMapping, PositionTargetsAreDefaultPlusScaledClampedAction) {
  const CommandMapping m = positionMapping(twoJoints());
  ASSERT_EQ(m.size(), 2);
  EXPECT_EQ(m.command(0, 0.0), 0.5);
  EXPECT_EQ(m.command(0, 1.0), 0.75);
  EXPECT_EQ(m.command(0, 3.0), 0.75);    // clamped to 1
  EXPECT_EQ(m.command(1, -7.0), -3.0);   // clamped to -1
  Eigen::VectorXd command;
  m.toCommand(Eigen::Vector2d(0.5, 0.5), &command);
  EXPECT_EQ(command, Eigen::Vector2d(0.625, 0.0));
}

TEST(CommandMapping, ToControlInvertsWithinTheRange) {
  const CommandMapping m = positionMapping(twoJoints());
  Eigen::VectorXd control;
  m.toControl(Eigen::Vector2d(0.625, 0.0), &control);
  EXPECT_EQ(control, Eigen::Vector2d(0.5, 0.5));
  // Beyond the range the inverse is not clamped: the receiver clamps.
  m.toControl(Eigen::Vector2d(1.5, -5.0), &control);
  EXPECT_EQ(control, Eigen::Vector2d(4.0, -2.0));
  // In place, as the simulator does.
  Eigen::VectorXd held = Eigen::Vector2d(0.625, 0.0);
  m.toControl(held, &held);
  EXPECT_EQ(held, Eigen::Vector2d(0.5, 0.5));
}

TEST(CommandMapping, EffortsAreGearTimesClampedControl) {
  const double inf = std::numeric_limits<double>::infinity();
  const CommandMapping m{Eigen::Vector2d::Zero(), Eigen::Vector2d(200.0, -2.5),
                         Eigen::Vector2d(-1.0, -inf), Eigen::Vector2d(1.0, inf)};
  EXPECT_EQ(m.command(0, 0.3), 200.0 * 0.3);
  EXPECT_EQ(m.command(0, 1.5), 200.0);
  EXPECT_EQ(m.command(1, 4.0), -10.0);
}

TEST(CommandMapping, SizesAndScalesAreChecked) {
  const CommandMapping m = positionMapping(twoJoints());
  Eigen::VectorXd out;
  EXPECT_THROW(m.toCommand(Eigen::Vector3d::Zero(), &out), std::invalid_argument);
  EXPECT_THROW(m.toControl(Eigen::VectorXd::Zero(1), &out), std::invalid_argument);
  std::vector<PdGains> flat = twoJoints();
  flat[1].scale = 0.0;
  try {
    positionMapping(flat);
    ADD_FAILURE() << "accepted a zero scale";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PD actuator 1"), std::string::npos) << e.what();
  }
}

TEST(CommandMapping, EnvironmentTargetsAreTheMappings) {
  EnvironmentSettings settings;
  settings.task_file = std::string(TRPO_SOURCE_DIR) + "/test/ros/data/pd_arm.yaml";
  Environment env(settings);
  const CommandMapping m = positionMapping(env.task().pd);
  env.reset();
  EXPECT_EQ(env.positionTargets(), m.offset);
  const Eigen::Vector2d action(0.3, -4.0);
  env.stepControl(action);
  Eigen::VectorXd targets;
  m.toCommand(action, &targets);
  EXPECT_EQ(env.positionTargets(), targets);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
