#include "trpo_ros/sim/base_state_sync.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace trpo_ros {
namespace {

bool readsOrientation(Quantity q) {
  return q == Quantity::kBaseQuaternion || q == Quantity::kBaseGravity ||
         q == Quantity::kBaseTilt || q == Quantity::kBaseAngularVelocity;
}

}  // namespace

BaseOrientationSource parseBaseOrientationSource(const std::string& source) {
  if (source == "odometry") return BaseOrientationSource::kOdometry;
  if (source == "imu") return BaseOrientationSource::kImu;
  throw std::invalid_argument("~base_orientation_source must be 'odometry' (nav_msgs/Odometry) "
                              "or 'imu' (sensor_msgs/Imu), got '" + source + "'");
}

BaseStateNeeds baseStateNeeds(const Task& task, BaseOrientationSource source) {
  BaseStateNeeds needs;
  std::vector<std::string> parts;
  const auto add = [&](const std::string& part) {
    if (std::find(parts.begin(), parts.end(), part) == parts.end()) parts.push_back(part);
  };
  const bool imu = source == BaseOrientationSource::kImu;
  for (const ObservationEntry& entry : task.observation) {
    switch (entry.quantity) {
      case Quantity::kContactForce:
        throw std::invalid_argument("task '" + task.name + "' observes contact forces (" +
                                    entry.key + "), which no standard message carries");
      case Quantity::kBaseHeight:
        needs.odometry = true;
        add("base_height from nav_msgs/Odometry pose.pose.position.z");
        break;
      case Quantity::kBaseQposQuaternion:
        throw std::invalid_argument(
            "task '" + task.name + "' observes the base quaternion as MuJoCo integrates it (" +
            entry.key + ", form: qpos), whose sign depends on the path, which no estimator "
            "reproduces; train with form: gravity (robots/ant) or quaternion to deploy");
      case Quantity::kBaseWorldLinearVelocity:
        throw std::invalid_argument(
            "task '" + task.name + "' observes the base linear velocity in the world frame (" +
            entry.key + ", frame: world), whose heading a robot's odometry or IMU does not share "
            "with the simulation; train with frame: base (robots/ant) to deploy");
      case Quantity::kBaseLinearVelocity:
        needs.odometry = true;
        add("base_linear_velocity from nav_msgs/Odometry twist.twist.linear");
        break;
      case Quantity::kBaseAngularVelocity:
        (imu ? needs.imu : needs.odometry) = true;
        add(imu ? "base_angular_velocity from sensor_msgs/Imu angular_velocity"
                : "base_angular_velocity from nav_msgs/Odometry twist.twist.angular");
        break;
      default:
        if (readsOrientation(entry.quantity)) {
          (imu ? needs.imu : needs.odometry) = true;
          add(imu ? "base_orientation from sensor_msgs/Imu orientation"
                  : "base_orientation from nav_msgs/Odometry pose.pose.orientation");
        }
        break;
    }
  }
  for (std::size_t i = 0; i < parts.size(); ++i) needs.description += (i ? "; " : "") + parts[i];
  return needs;
}

BaseStateSync::BaseStateSync(const BaseStateNeeds& needs, std::string odometry_name,
                             std::string imu_name, double max_lag, double timeout)
    : needs_(needs),
      odometry_name_(std::move(odometry_name)),
      imu_name_(std::move(imu_name)),
      max_lag_(max_lag),
      timeout_(timeout) {
  if (!(max_lag > 0.0) || !(timeout > 0.0)) {
    throw std::invalid_argument("BaseStateSync: max_lag and timeout must be > 0 s, got " +
                                std::to_string(max_lag) + " and " + std::to_string(timeout));
  }
}

void BaseStateSync::mark(double stamp, double received, Source* source) {
  source->have = true;
  source->stamp = stamp;
  source->received = received;
}

void BaseStateSync::hold(double stamp, double received) {
  pending_ = true;
  pending_stamp_ = stamp;
  pending_received_ = received;
}

bool BaseStateSync::takeReady(double now) {
  if (!pending_) return false;
  if (now != 0.0 && now - pending_received_ > timeout_) {
    pending_ = false;  // too old to answer
    return false;
  }
  // An unstamped joint state (stamp 0) is taken as of now.
  const double stamp = pending_stamp_ != 0.0 ? pending_stamp_ : now;
  if (needs_.odometry && !(odometry_.have && odometry_.stamp >= stamp - max_lag_)) return false;
  if (needs_.imu && !(imu_.have && imu_.stamp >= stamp - max_lag_)) return false;
  pending_ = false;
  return true;
}

std::string BaseStateSync::staleSource(bool needed, const Source& source, const std::string& name,
                                       double now) const {
  if (!needed) return "";
  if (!source.have) return "no good " + name + " yet (the policy observes the base)";
  const double age = now - source.received;
  if (age <= timeout_) return "";
  std::ostringstream message;
  message << "base state stale: the last good " << name << " is " << age
          << " s old (watchdog_timeout " << timeout_ << " s)";
  return message.str();
}

std::string BaseStateSync::stale(double now) const {
  const std::string odometry = staleSource(needs_.odometry, odometry_, odometry_name_, now);
  return odometry.empty() ? staleSource(needs_.imu, imu_, imu_name_, now) : odometry;
}

}  // namespace trpo_ros
