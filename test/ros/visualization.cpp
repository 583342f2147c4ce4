// Any MuJoCo model in rviz: geomMarkers for every geom type on a hand-written model, and
// simulator_node's body TF and ~visual markers against MuJoCo's own kinematics.
#include <cmath>
#include <string>

#include <mujoco/mujoco.h>
#include <std_srvs/SetBool.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <trpo_ros/Step.h>

#include "deploy_helpers.h"
#include "trpo_ros/ros/model_visualization.h"

namespace trpo_ros {
namespace {

using visualization_msgs::Marker;

// One geom of each shape: sizes and poses chosen so each marker's scale and pose can
// be written down by hand.
constexpr char kAllShapes[] = R"(
<mujoco>
  <asset>
    <mesh name="tetra" vertex="0 0 0  1 0 0  0 1 0  0 0 1"/>
    <material name="red" rgba="1 0 0 1"/>
  </asset>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1" rgba="0.1 0.2 0.3 1"/>
    <body name="base" pos="1 2 3">
      <freejoint/>
      <geom name="ball" type="sphere" size="0.5" pos="0.1 0 0" rgba="0 1 0 0.5"/>
      <geom name="egg" type="ellipsoid" size="0.1 0.2 0.3" material="red"/>
      <geom name="brick" type="box" size="0.1 0.2 0.3" pos="0 0 1" quat="0 0 0 1"/>
      <geom name="can" type="cylinder" size="0.25 0.75"/>
      <geom name="pill" type="capsule" size="0.1 0.4" pos="0 1 0"/>
      <geom name="hidden" type="sphere" size="1" group="3"/>
      <body>
        <joint type="hinge" axis="0 0 1"/>
        <geom name="tetra" type="mesh" mesh="tetra"/>
      </body>
    </body>
  </worldbody>
</mujoco>)";

void expectScale(const Marker& m, double x, double y, double z) {
  EXPECT_DOUBLE_EQ(m.scale.x, x) << m.id;
  EXPECT_DOUBLE_EQ(m.scale.y, y) << m.id;
  EXPECT_DOUBLE_EQ(m.scale.z, z) << m.id;
}

TEST(GeomMarkers, EveryShapeInItsBodyFrame) {
  mjModel* model = test::loadModelText(kAllShapes);
  ASSERT_NE(model, nullptr);
  const auto markers = geomMarkers(model, "robot/").markers;
  // floor, ball, egg, brick, can, pill + 2 caps, tetra; the group-3 geom is not shown.
  ASSERT_EQ(markers.size(), 9u);
  for (std::size_t i = 0; i < markers.size(); ++i) {
    EXPECT_EQ(markers[i].id, static_cast<int>(i));
    EXPECT_EQ(markers[i].ns, "geoms");
    EXPECT_EQ(markers[i].action, Marker::ADD);
  }
  const Marker& floor = markers[0];
  EXPECT_EQ(floor.header.frame_id, "world");
  EXPECT_EQ(floor.type, Marker::CUBE);
  expectScale(floor, 20.0, 20.0, 0.002);  // infinite plane: 20 m x 20 m
  EXPECT_FLOAT_EQ(floor.color.b, 0.3f);

  const Marker& ball = markers[1];
  EXPECT_EQ(ball.header.frame_id, "robot/base");
  EXPECT_EQ(ball.type, Marker::SPHERE);
  expectScale(ball, 1.0, 1.0, 1.0);
  EXPECT_DOUBLE_EQ(ball.pose.position.x, 0.1);
  EXPECT_FLOAT_EQ(ball.color.a, 0.5f);

  const Marker& egg = markers[2];
  EXPECT_EQ(egg.type, Marker::SPHERE);
  expectScale(egg, 0.2, 0.4, 0.6);
  EXPECT_FLOAT_EQ(egg.color.r, 1.0f);  // the material's colour
  EXPECT_FLOAT_EQ(egg.color.g, 0.0f);

  const Marker& brick = markers[3];
  EXPECT_EQ(brick.type, Marker::CUBE);
  expectScale(brick, 0.2, 0.4, 0.6);
  EXPECT_DOUBLE_EQ(brick.pose.position.z, 1.0);
  EXPECT_DOUBLE_EQ(std::abs(brick.pose.orientation.z), 1.0);  // 180 degrees about z

  const Marker& can = markers[4];
  EXPECT_EQ(can.type, Marker::CYLINDER);
  expectScale(can, 0.5, 0.5, 1.5);

  const Marker& pill = markers[5];
  EXPECT_EQ(pill.type, Marker::CYLINDER);
  expectScale(pill, 0.2, 0.2, 0.8);
  for (int side = 0; side < 2; ++side) {
    const Marker& cap = markers[6 + side];
    EXPECT_EQ(cap.type, Marker::SPHERE);
    expectScale(cap, 0.2, 0.2, 0.2);
    EXPECT_DOUBLE_EQ(cap.pose.position.y, 1.0);
    EXPECT_NEAR(cap.pose.position.z, side == 0 ? -0.4 : 0.4, 1e-12);
  }

  const Marker& tetra = markers[8];
  EXPECT_EQ(tetra.header.frame_id, "robot/body2");  // unnamed body
  EXPECT_EQ(tetra.type, Marker::TRIANGLE_LIST);
  EXPECT_EQ(tetra.points.size(), 3u * model->mesh_facenum[0]);
  mj_deleteModel(model);
}

TEST(BodyTransforms, MuJoCoGlobalPoses) {
  mjModel* model = test::loadModelText(kAllShapes);
  ASSERT_NE(model, nullptr);
  mjData* data = mj_makeData(model);
  data->qpos[0] = 4.0;       // base x
  data->qpos[3] = std::cos(0.3);  // base rotated 0.6 rad about z
  data->qpos[6] = std::sin(0.3);
  data->qpos[7] = 1.0;       // the hinge
  mj_kinematics(model, data);
  std::vector<geometry_msgs::TransformStamped> transforms;
  bodyTransforms(model, data, "p/", ros::Time(2.5), &transforms);
  ASSERT_EQ(transforms.size(), 3u);
  EXPECT_EQ(transforms[0].header.frame_id, "world");
  EXPECT_EQ(transforms[0].child_frame_id, "p/base");
  EXPECT_EQ(transforms[1].child_frame_id, "p/body2");
  EXPECT_EQ(transforms[0].header.stamp, ros::Time(2.5));
  EXPECT_DOUBLE_EQ(transforms[0].transform.translation.x, 4.0);
  EXPECT_DOUBLE_EQ(transforms[0].transform.translation.z, 3.0);
  EXPECT_NEAR(transforms[0].transform.rotation.z, std::sin(0.3), 1e-12);
  EXPECT_NEAR(transforms[1].transform.rotation.w, data->xquat[8], 0.0);
  EXPECT_EQ(transforms[2].child_frame_id, "p/track");  // under the base, on the floor
  EXPECT_DOUBLE_EQ(transforms[2].transform.translation.x, 4.0);
  EXPECT_DOUBLE_EQ(transforms[2].transform.translation.y, 2.0);
  EXPECT_DOUBLE_EQ(transforms[2].transform.translation.z, 0.0);
  EXPECT_DOUBLE_EQ(transforms[2].transform.rotation.w, 1.0);
  mj_deleteData(data);
  mj_deleteModel(model);
}

// The simulator's TF and markers for walker2d, checked against MuJoCo's kinematics of
// the state the simulator reports.
TEST(SimulatorVisualization, BodyPosesAndGeoms) {
  ros::NodeHandle node;
  visualization_msgs::MarkerArray visual;
  bool have_visual = false;
  ros::Subscriber subscriber = node.subscribe<visualization_msgs::MarkerArray>(
      "/simulator/visual", 1, [&](const visualization_msgs::MarkerArray::ConstPtr& msg) {
        visual = *msg;
        have_visual = true;
      });
  ASSERT_TRUE(test::spinUntil([&] { return have_visual; }, 20.0));

  char error[1000] = "";
  const std::string model_file = std::string(TRPO_SOURCE_DIR) + "/urdf/walker2d.xml";
  mjModel* model = mj_loadXML(model_file.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(model, nullptr) << error;
  EXPECT_EQ(visual.markers.size(), geomMarkers(model, "mujoco/").markers.size());
  bool has_torso = false;
  for (const Marker& m : visual.markers) has_torso = has_torso || m.header.frame_id == "mujoco/torso";
  EXPECT_TRUE(has_torso);

  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  ASSERT_TRUE(ros::service::waitForService("/simulator/step", ros::Duration(20.0)));
  ros::ServiceClient step = node.serviceClient<Step>("/simulator/step");
  mjData* data = mj_makeData(model);
  const int torso = mj_name2id(model, mjOBJ_BODY, "torso");
  ASSERT_GE(torso, 1);
  // Steps until a TF after the step arrives (the first may be rate-limited away).
  Step call;
  call.request.steps = 1;  // one publish per call, so the TF is not rate-limited away
  bool matched = false;
  for (int attempt = 0; attempt < 20 && !matched; ++attempt) {
    ASSERT_TRUE(step.call(call));
    const auto& state = call.response.state;
    ASSERT_EQ(static_cast<int>(state.qpos.size()), model->nq);
    for (int i = 0; i < model->nq; ++i) data->qpos[i] = state.qpos[i];
    mj_kinematics(model, data);
    test::spinUntil([&] { return false; }, 0.2);
    geometry_msgs::TransformStamped t;
    try {
      t = buffer.lookupTransform("world", "mujoco/torso", ros::Time(0));
    } catch (const tf2::TransformException&) {
      continue;
    }
    matched = std::abs(t.transform.translation.x - data->xpos[3 * torso]) < 1e-12 &&
              std::abs(t.transform.translation.z - data->xpos[3 * torso + 2]) < 1e-12 &&
              std::abs(t.transform.rotation.w - data->xquat[4 * torso]) < 1e-12 &&
              std::abs(t.transform.rotation.y - data->xquat[4 * torso + 2]) < 1e-12;
  }
  EXPECT_TRUE(matched) << "no TF of mujoco/torso equal to MuJoCo's pose of the stepped state";
  mj_deleteData(data);
  mj_deleteModel(model);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) { return trpo_ros::test::testMain(argc, argv, "visualization_test"); }
