// Units of /command: efforts are gear x control, the layout names the actuators, bad
// settings are refused, and ~command_units normalized passes controls through.
#include <string>

#include <mujoco/mujoco.h>
#include <std_msgs/Float64MultiArray.h>
#include <trpo_ros/Step.h>

#include "deploy_helpers.h"
#include "trpo_ros/ros/command_units.h"

namespace trpo_ros {
namespace {

std::string twoMotors(const std::string& second_gear) {
  return R"(<mujoco><worldbody><body><joint name="a" type="hinge"/><geom size="0.1"/>
            <body><joint name="b" type="slide"/><geom size="0.1"/></body></body></worldbody>
            <actuator><motor name="ma" joint="a" gear="150"/>
            <motor name="mb" joint="b" gear=")" + second_gear + R"("/></actuator></mujoco>)";
}

TEST(CommandUnits, ParsedByName) {
  EXPECT_EQ(parseCommandUnits("effort"), CommandUnits::kEffort);
  EXPECT_EQ(parseCommandUnits("normalized"), CommandUnits::kNormalized);
  try {
    parseCommandUnits("newtons");
    FAIL() << "accepted 'newtons'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'newtons'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("effort"), std::string::npos) << e.what();
  }
}

TEST(CommandUnits, EffortScaleIsTheGear) {
  mjModel* model = test::loadModelText(twoMotors("-2.5"));
  ASSERT_NE(model, nullptr);
  const Eigen::VectorXd effort = commandScale(model, CommandUnits::kEffort);
  ASSERT_EQ(effort.size(), 2);
  EXPECT_EQ(effort[0], 150.0);
  EXPECT_EQ(effort[1], -2.5);
  EXPECT_EQ(commandScale(model, CommandUnits::kNormalized), Eigen::VectorXd::Ones(2));
  mj_deleteModel(model);
}

TEST(CommandUnits, ZeroGearRefusedForEfforts) {
  mjModel* model = test::loadModelText(twoMotors("0"));
  ASSERT_NE(model, nullptr);
  try {
    commandScale(model, CommandUnits::kEffort);
    FAIL() << "accepted a zero gear";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'mb'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(commandScale(model, CommandUnits::kNormalized).size(), 2);
  mj_deleteModel(model);
}

TEST(CommandUnits, LayoutNamesTheActuators) {
  const std_msgs::MultiArrayLayout layout = commandLayout({"thigh_motor", "leg_motor", "foot_motor"});
  ASSERT_EQ(layout.dim.size(), 1u);
  EXPECT_EQ(layout.dim[0].label, "thigh_motor,leg_motor,foot_motor");
  EXPECT_EQ(layout.dim[0].size, 3u);
  EXPECT_EQ(layout.dim[0].stride, 3u);
  EXPECT_EQ(layout.data_offset, 0u);
}

// ~command_units normalized: a command of 0.5 is the control 0.5 (not 0.5 N / gear 10).
TEST(CommandUnits, NormalizedSimulatorAppliesControls) {
  ros::NodeHandle node;
  ros::Publisher command = node.advertise<std_msgs::Float64MultiArray>("/command", 1, true);
  ASSERT_TRUE(ros::service::waitForService("/simulator/step", ros::Duration(20.0)));
  ros::ServiceClient step = node.serviceClient<Step>("/simulator/step");
  ASSERT_TRUE(test::spinUntil([&] { return command.getNumSubscribers() > 0; }, 20.0));
  std_msgs::Float64MultiArray msg;
  msg.data = {0.5};
  Step call;
  call.request.steps = 1;
  // Sent again before every step: an episode that ends resets the held command to zero.
  ASSERT_TRUE(test::spinUntil(
      [&] {
        command.publish(msg);
        return step.call(call) && call.response.state.ctrl == std::vector<double>{0.5};
      },
      10.0))
      << "the paused simulator never applied the control 0.5";
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "command_units_test"); }
