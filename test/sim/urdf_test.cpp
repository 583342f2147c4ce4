// Each robot's URDF (parsed with urdfdom) against its MuJoCo model: the same joints
// (names, types, axes, limits, damping, actuator effort), and, in several
// configurations, the same joint anchors and axes in the world, link frames, masses,
// centres of mass, inertias and visual capsule/box sizes and placements.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "trpo_ros/sim/random.h"

namespace trpo_ros {
namespace {

const std::string kModelDir = TRPO_SOURCE_DIR "/urdf";
constexpr double kTolerance = 1e-9;
// URDF has no unlimited prismatic joint; +-1000 m stands for an unlimited MuJoCo slide.
constexpr double kUnlimitedSlide = 1000.0;

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() << pose.position.x, pose.position.y, pose.position.z;
  t.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .toRotationMatrix();
  return t;
}

Eigen::Vector3d toVector(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

Eigen::Matrix3d rowMajor3(const mjtNum* m) {
  Eigen::Matrix3d r;
  r << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return r;
}

Eigen::Vector3d vec3(const mjtNum* v) { return {v[0], v[1], v[2]}; }

// World poses of every URDF link and joint frame (before the joint's motion) at the
// given joint values.
struct UrdfPoses {
  std::map<std::string, Eigen::Isometry3d> links;
  std::map<std::string, Eigen::Isometry3d> joints;
};

void forwardKinematics(const urdf::ModelInterface& model, const urdf::LinkConstSharedPtr& link,
                       const Eigen::Isometry3d& pose, const std::map<std::string, double>& q,
                       UrdfPoses* poses) {
  poses->links[link->name] = pose;
  for (const urdf::JointSharedPtr& joint : link->child_joints) {
    const Eigen::Isometry3d frame = pose * toIsometry(joint->parent_to_joint_origin_transform);
    poses->joints[joint->name] = frame;
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d axis = toVector(joint->axis);
    const auto value = q.find(joint->name);
    const double v = value == q.end() ? 0.0 : value->second;
    if (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::CONTINUOUS) {
      motion.linear() = Eigen::AngleAxisd(v, axis.normalized()).toRotationMatrix();
    } else if (joint->type == urdf::Joint::PRISMATIC) {
      motion.translation() = axis * v;
    }
    forwardKinematics(model, model.getLink(joint->child_link_name), frame * motion, q, poses);
  }
}

class RobotDescription : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    const std::string robot = GetParam();
    char error[1024] = "";
    model_ = mj_loadXML((kModelDir + "/" + robot + ".xml").c_str(), nullptr, error, sizeof(error));
    ASSERT_NE(model_, nullptr) << error;
    data_ = mj_makeData(model_);
    urdf_ = urdf::parseURDFFile(kModelDir + "/" + robot + ".urdf");
    ASSERT_TRUE(urdf_) << "urdfdom could not parse " << robot << ".urdf";
  }
  void TearDown() override {
    if (data_) mj_deleteData(data_);
    if (model_) mj_deleteModel(model_);
  }

  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  urdf::ModelInterfaceSharedPtr urdf_;
};

TEST_P(RobotDescription, SameJoints) {
  int movable = 0;
  for (const auto& entry : urdf_->joints_) {
    if (entry.second->type != urdf::Joint::FIXED) ++movable;
  }
  EXPECT_EQ(movable, model_->njnt) << "movable URDF joints vs MuJoCo joints";
  EXPECT_EQ(urdf_->getRoot()->name, "world");

  for (int j = 0; j < model_->njnt; ++j) {
    const std::string name = mj_id2name(model_, mjOBJ_JOINT, j);
    SCOPED_TRACE("joint " + name);
    const urdf::JointConstSharedPtr joint = urdf_->getJoint(name);
    ASSERT_TRUE(joint) << "missing in the URDF";
    const bool limited = model_->jnt_limited[j];
    const double* range = model_->jnt_range + 2 * j;
    if (model_->jnt_type[j] == mjJNT_HINGE) {
      EXPECT_EQ(joint->type, limited ? urdf::Joint::REVOLUTE : urdf::Joint::CONTINUOUS);
    } else {
      ASSERT_EQ(model_->jnt_type[j], mjJNT_SLIDE);
      EXPECT_EQ(joint->type, urdf::Joint::PRISMATIC);
    }
    ASSERT_TRUE(joint->limits);
    if (limited) {
      EXPECT_NEAR(joint->limits->lower, range[0], kTolerance);
      EXPECT_NEAR(joint->limits->upper, range[1], kTolerance);
    } else if (joint->type == urdf::Joint::PRISMATIC) {
      EXPECT_LE(joint->limits->lower, -kUnlimitedSlide);
      EXPECT_GE(joint->limits->upper, kUnlimitedSlide);
    }
    // Effort: the actuator's force at full control, 0 for passive joints.
    double effort = 0.0;
    for (int u = 0; u < model_->nu; ++u) {
      if (model_->actuator_trnid[2 * u] != j) continue;
      const double* ctrl = model_->actuator_ctrlrange + 2 * u;
      effort = std::abs(model_->actuator_gear[6 * u]) * std::max(std::abs(ctrl[0]), std::abs(ctrl[1]));
    }
    EXPECT_NEAR(joint->limits->effort, effort, kTolerance);
    ASSERT_TRUE(joint->dynamics);
    EXPECT_NEAR(joint->dynamics->damping, model_->dof_damping[model_->jnt_dofadr[j]], kTolerance);
  }
}

TEST_P(RobotDescription, SameKinematicsAndInertiaInEveryConfiguration) {
  Rng rng(5);
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE("configuration " + std::to_string(trial));
    // Trial 0: the model's reference pose; then random poses within the limits.
    std::map<std::string, double> q;
    for (int j = 0; j < model_->njnt; ++j) {
      const int adr = model_->jnt_qposadr[j];
      double value = model_->qpos0[adr];
      if (trial > 0) {
        value = model_->jnt_limited[j]
                    ? rng.uniform(model_->jnt_range[2 * j], model_->jnt_range[2 * j + 1])
                    : value + rng.uniform(-1.0, 1.0);
      }
      data_->qpos[adr] = value;
      q[mj_id2name(model_, mjOBJ_JOINT, j)] = value;
    }
    mj_kinematics(model_, data_);
    UrdfPoses poses;
    forwardKinematics(*urdf_, urdf_->getRoot(), Eigen::Isometry3d::Identity(), q, &poses);

    for (int j = 0; j < model_->njnt; ++j) {
      const std::string name = mj_id2name(model_, mjOBJ_JOINT, j);
      SCOPED_TRACE("joint " + name);
      const urdf::JointConstSharedPtr joint = urdf_->getJoint(name);
      ASSERT_TRUE(joint);
      const Eigen::Isometry3d& frame = poses.joints.at(name);
      const Eigen::Vector3d axis = frame.linear() * toVector(joint->axis).normalized();
      EXPECT_LT((axis - vec3(data_->xaxis + 3 * j)).norm(), kTolerance) << "world axis";
      // A slide's anchor does not affect its motion; a hinge turns about its anchor.
      if (model_->jnt_type[j] == mjJNT_HINGE) {
        EXPECT_LT((frame.translation() - vec3(data_->xanchor + 3 * j)).norm(), kTolerance)
            << "world anchor";
      }
    }

    for (int b = 1; b < model_->nbody; ++b) {
      const std::string name = mj_id2name(model_, mjOBJ_BODY, b);
      SCOPED_TRACE("link " + name);
      const urdf::LinkConstSharedPtr link = urdf_->getLink(name);
      ASSERT_TRUE(link) << "missing in the URDF";
      const Eigen::Isometry3d& pose = poses.links.at(name);
      EXPECT_LT((pose.linear() - rowMajor3(data_->xmat + 9 * b)).norm(), kTolerance) << "orientation";

      ASSERT_TRUE(link->inertial) << "no inertial";
      const urdf::Inertial& inertial = *link->inertial;
      EXPECT_NEAR(inertial.mass, model_->body_mass[b], kTolerance);
      const Eigen::Isometry3d com = pose * toIsometry(inertial.origin);
      EXPECT_LT((com.translation() - vec3(data_->xipos + 3 * b)).norm(), kTolerance) << "centre of mass";
      Eigen::Matrix3d inertia;
      inertia << inertial.ixx, inertial.ixy, inertial.ixz, inertial.ixy, inertial.iyy, inertial.iyz,
          inertial.ixz, inertial.iyz, inertial.izz;
      const Eigen::Matrix3d world_inertia = com.linear() * inertia * com.linear().transpose();
      const Eigen::Matrix3d principal = rowMajor3(data_->ximat + 9 * b);
      const Eigen::Matrix3d expected =
          principal * vec3(model_->body_inertia + 3 * b).asDiagonal() * principal.transpose();
      EXPECT_LT((world_inertia - expected).norm(), kTolerance) << "inertia";
    }

    // Visuals: every capsule (a cylinder and two spheres) and box of a body, same size
    // and world placement. World geoms other than planes are on the world link.
    for (int g = 0; g < model_->ngeom; ++g) {
      const int type = model_->geom_type[g];
      if (type == mjGEOM_PLANE) continue;
      const int b = model_->geom_bodyid[g];
      const std::string link_name = b == 0 ? "world" : mj_id2name(model_, mjOBJ_BODY, b);
      SCOPED_TRACE("geom " + std::to_string(g) + " of " + link_name);
      const urdf::LinkConstSharedPtr link = urdf_->getLink(link_name);
      ASSERT_TRUE(link);
      const Eigen::Vector3d centre = vec3(data_->geom_xpos + 3 * g);
      const Eigen::Matrix3d rotation = rowMajor3(data_->geom_xmat + 9 * g);
      const double* size = model_->geom_size + 3 * g;
      int cylinders = 0, spheres = 0, boxes = 0;
      for (const urdf::VisualSharedPtr& visual : link->visual_array) {
        const Eigen::Isometry3d placed = poses.links.at(link_name) * toIsometry(visual->origin);
        const urdf::Geometry& geometry = *visual->geometry;
        if (type == mjGEOM_CAPSULE && geometry.type == urdf::Geometry::CYLINDER) {
          const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
          const bool here = (placed.translation() - centre).norm() < kTolerance;
          const bool along = placed.linear().col(2).cross(rotation.col(2)).norm() < kTolerance;
          if (here && along && std::abs(cylinder.radius - size[0]) < kTolerance &&
              std::abs(cylinder.length - 2 * size[1]) < kTolerance) {
            ++cylinders;
          }
        } else if (type == mjGEOM_CAPSULE && geometry.type == urdf::Geometry::SPHERE) {
          const auto& sphere = static_cast<const urdf::Sphere&>(geometry);
          for (const double end : {-size[1], size[1]}) {
            const Eigen::Vector3d cap = centre + end * rotation.col(2);
            if ((placed.translation() - cap).norm() < kTolerance &&
                std::abs(sphere.radius - size[0]) < kTolerance) {
              ++spheres;
            }
          }
        } else if (type == mjGEOM_BOX && geometry.type == urdf::Geometry::BOX) {
          const auto& box = static_cast<const urdf::Box&>(geometry);
          const Eigen::Vector3d full(box.dim.x, box.dim.y, box.dim.z);
          if ((placed.translation() - centre).norm() < kTolerance &&
              (placed.linear() - rotation).norm() < kTolerance &&
              (full - 2 * vec3(size)).norm() < kTolerance) {
            ++boxes;
          }
        }
      }
      if (type == mjGEOM_CAPSULE) {
        EXPECT_EQ(cylinders, 1) << "capsule cylinder";
        EXPECT_EQ(spheres, 2) << "capsule end spheres";
      } else if (type == mjGEOM_BOX) {
        EXPECT_EQ(boxes, 1) << "box";
      } else {
        ADD_FAILURE() << "geom type " << type << " has no URDF counterpart in this test";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, RobotDescription,
                         ::testing::Values("cartpole", "swimmer", "hopper", "walker2d"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::string(info.param);
                         });

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
