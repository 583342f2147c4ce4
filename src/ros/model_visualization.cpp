#include "trpo_ros/ros/model_visualization.h"

#include <mujoco/mujoco.h>

namespace trpo_ros {
namespace {

/// Half extent (m) given to a plane the model makes infinite (size 0).
constexpr double kInfinitePlaneHalfSize = 10.0;
/// Thickness (m) of the box that shows a plane.
constexpr double kPlaneThickness = 0.002;
/// MuJoCo shows geom groups 0, 1 and 2 by default; higher groups are collision-only.
constexpr int kFirstHiddenGroup = 3;

geometry_msgs::Pose pose(const mjtNum position[3], const mjtNum quaternion[4]) {
  geometry_msgs::Pose p;
  p.position.x = position[0];
  p.position.y = position[1];
  p.position.z = position[2];
  // MuJoCo quaternions are (w, x, y, z).
  p.orientation.w = quaternion[0];
  p.orientation.x = quaternion[1];
  p.orientation.y = quaternion[2];
  p.orientation.z = quaternion[3];
  return p;
}

void setScale(visualization_msgs::Marker* marker, double x, double y, double z) {
  marker->scale.x = x;
  marker->scale.y = y;
  marker->scale.z = z;
}

std_msgs::ColorRGBA colour(const mjModel* model, int geom) {
  const int material = model->geom_matid[geom];
  const float* rgba = material >= 0 ? model->mat_rgba + 4 * material : model->geom_rgba + 4 * geom;
  std_msgs::ColorRGBA c;
  c.r = rgba[0];
  c.g = rgba[1];
  c.b = rgba[2];
  c.a = rgba[3];
  return c;
}

void addMeshTriangles(const mjModel* model, int mesh, visualization_msgs::Marker* marker) {
  const int vertex0 = model->mesh_vertadr[mesh];
  const int face0 = model->mesh_faceadr[mesh];
  for (int f = 0; f < model->mesh_facenum[mesh]; ++f) {
    for (int corner = 0; corner < 3; ++corner) {
      const int v = vertex0 + model->mesh_face[3 * (face0 + f) + corner];
      geometry_msgs::Point point;
      point.x = model->mesh_vert[3 * v];
      point.y = model->mesh_vert[3 * v + 1];
      point.z = model->mesh_vert[3 * v + 2];
      marker->points.push_back(point);
    }
  }
}

}  // namespace

std::string bodyFrame(const mjModel_* model, int body, const std::string& prefix) {
  if (body == 0) return "world";
  const char* name = mj_id2name(model, mjOBJ_BODY, body);
  return prefix + (name != nullptr && name[0] != '\0' ? std::string(name)
                                                      : "body" + std::to_string(body));
}

visualization_msgs::MarkerArray geomMarkers(const mjModel_* model, const std::string& prefix) {
  visualization_msgs::MarkerArray markers;
  for (int g = 0; g < model->ngeom; ++g) {
    if (model->geom_group[g] >= kFirstHiddenGroup) continue;
    const mjtNum* size = model->geom_size + 3 * g;
    visualization_msgs::Marker marker;
    marker.header.frame_id = bodyFrame(model, model->geom_bodyid[g], prefix);
    marker.ns = "geoms";
    marker.action = visualization_msgs::Marker::ADD;
    marker.pose = pose(model->geom_pos + 3 * g, model->geom_quat + 4 * g);
    marker.color = colour(model, g);
    marker.frame_locked = true;
    switch (model->geom_type[g]) {
      case mjGEOM_SPHERE:
        marker.type = visualization_msgs::Marker::SPHERE;
        setScale(&marker, 2 * size[0], 2 * size[0], 2 * size[0]);
        break;
      case mjGEOM_ELLIPSOID:
        marker.type = visualization_msgs::Marker::SPHERE;
        setScale(&marker, 2 * size[0], 2 * size[1], 2 * size[2]);
        break;
      case mjGEOM_BOX:
        marker.type = visualization_msgs::Marker::CUBE;
        setScale(&marker, 2 * size[0], 2 * size[1], 2 * size[2]);
        break;
      case mjGEOM_CYLINDER:
      case mjGEOM_CAPSULE:  // size: radius, half length along the geom's z axis
        marker.type = visualization_msgs::Marker::CYLINDER;
        setScale(&marker, 2 * size[0], 2 * size[0], 2 * size[1]);
        break;
      case mjGEOM_PLANE: {
        const double half_x = size[0] > 0 ? size[0] : kInfinitePlaneHalfSize;
        const double half_y = size[1] > 0 ? size[1] : kInfinitePlaneHalfSize;
        marker.type = visualization_msgs::Marker::CUBE;
        setScale(&marker, 2 * half_x, 2 * half_y, kPlaneThickness);
        break;
      }
      case mjGEOM_MESH:
        marker.type = visualization_msgs::Marker::TRIANGLE_LIST;
        setScale(&marker, 1, 1, 1);
        addMeshTriangles(model, model->geom_dataid[g], &marker);
        break;
      default:  // height fields: not shown
        continue;
    }
    marker.id = static_cast<int>(markers.markers.size());
    markers.markers.push_back(marker);
    if (model->geom_type[g] != mjGEOM_CAPSULE) continue;
    // The capsule's two caps: spheres at +-half length along its axis.
    for (const double side : {-1.0, 1.0}) {
      visualization_msgs::Marker cap = marker;
      cap.type = visualization_msgs::Marker::SPHERE;
      setScale(&cap, 2 * size[0], 2 * size[0], 2 * size[0]);
      const mjtNum axis[3] = {0, 0, side * size[1]};
      mjtNum offset[3];
      mju_rotVecQuat(offset, axis, model->geom_quat + 4 * g);
      cap.pose.position.x += offset[0];
      cap.pose.position.y += offset[1];
      cap.pose.position.z += offset[2];
      cap.id = static_cast<int>(markers.markers.size());
      markers.markers.push_back(cap);
    }
  }
  return markers;
}

void bodyTransforms(const mjModel_* model, const mjData_* data, const std::string& prefix,
                    const ros::Time& stamp,
                    std::vector<geometry_msgs::TransformStamped>* transforms) {
  const auto bodies = static_cast<std::size_t>(model->nbody - 1);
  if (transforms->size() != bodies + 1) {
    transforms->resize(bodies + 1);
    for (std::size_t i = 0; i <= bodies; ++i) {
      (*transforms)[i].header.frame_id = "world";
      (*transforms)[i].child_frame_id =
          i < bodies ? bodyFrame(model, static_cast<int>(i) + 1, prefix) : prefix + "track";
    }
  }
  for (std::size_t i = 0; i < bodies; ++i) {
    const int b = static_cast<int>(i) + 1;
    geometry_msgs::TransformStamped& t = (*transforms)[i];
    t.header.stamp = stamp;
    t.transform.translation.x = data->xpos[3 * b];
    t.transform.translation.y = data->xpos[3 * b + 1];
    t.transform.translation.z = data->xpos[3 * b + 2];
    t.transform.rotation.w = data->xquat[4 * b];
    t.transform.rotation.x = data->xquat[4 * b + 1];
    t.transform.rotation.y = data->xquat[4 * b + 2];
    t.transform.rotation.z = data->xquat[4 * b + 3];
  }
  geometry_msgs::TransformStamped& track = transforms->back();
  track.header.stamp = stamp;
  track.transform.translation.x = data->xpos[3];
  track.transform.translation.y = data->xpos[4];
  track.transform.translation.z = 0.0;
  track.transform.rotation.w = 1.0;
}

}  // namespace trpo_ros
