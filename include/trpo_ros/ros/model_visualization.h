#pragma once
/// @file model_visualization.h
/// A MuJoCo model shown in rviz without a URDF: every body becomes a TF frame and every
/// visible geom a marker fixed in its body's frame, so any MJCF (or URDF loaded by
/// MuJoCo) model can be watched with a MarkerArray and a TF display.
///
/// Frames: the world body is `world`; body b >= 1 is `<prefix><name>` (an unnamed body is
/// `<prefix>body<b>`). Body transforms are published flat, each as a child of `world`, from
/// MuJoCo's global body poses (xpos, xquat), so no frame depends on another being
/// received. The prefix (default `mujoco/`) keeps these frames apart from the link frames
/// that robot_state_publisher makes from a URDF, so both can be shown at once.
///
/// Geoms: those of groups 0, 1 and 2 (MuJoCo's visible groups; group 3 and above are
/// collision-only by convention). Sphere, ellipsoid, box and cylinder map to rviz's shapes;
/// a capsule is a cylinder and two spheres; a plane is a thin box (20 m x 20 m where the
/// model makes it infinite); a mesh is a triangle list of its vertices. Height fields
/// are not shown. Colours are the geom's rgba, or its material's when it has one.

#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

struct mjModel_;
struct mjData_;

namespace trpo_ros {

/// Frame of body `body` (0 = world), as described in the file comment.
std::string bodyFrame(const mjModel_* model, int body, const std::string& prefix);

/// One ADD marker (or, for a capsule, three) per visible geom, in namespace `geoms`,
/// ids consecutive from 0, in the geom's body frame, lifetime forever, stamp 0 (rviz then
/// uses the latest transform of the frame).
visualization_msgs::MarkerArray geomMarkers(const mjModel_* model, const std::string& prefix);

/// The pose of every body b >= 1 in `world` (MuJoCo's xpos, xquat after mj_kinematics
/// or mj_forward), then a frame `<prefix>track` under body 1's x and y at height 0, not
/// rotated (for a camera that follows the robot over the floor, as MuJoCo's trackcom
/// cameras do), all stamped `stamp`, into `transforms` (resized to nbody; allocates
/// only on the first call). Needs a model with at least one body besides the world.
void bodyTransforms(const mjModel_* model, const mjData_* data, const std::string& prefix,
                    const ros::Time& stamp,
                    std::vector<geometry_msgs::TransformStamped>* transforms);

}  // namespace trpo_ros
