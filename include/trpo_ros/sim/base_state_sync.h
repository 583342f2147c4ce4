#pragma once
/// @file base_state_sync.h
/// A floating-base controller's base state, without ROS: which base messages a task's
/// observation needs (nav_msgs/Odometry, sensor_msgs/Imu; the field-by-field mapping is in
/// ros/base_state.h), and BaseStateSync, which decides when a joint state can be answered
/// with the base state of its own instant.
///
/// Times are seconds on one clock (ROS time: simulated time under /use_sim_time); a
/// `received` time of 0 means the clock has not started (no /clock yet), and ages are then
/// not measured.

#include <string>

#include "trpo_ros/sim/task.h"

namespace trpo_ros {

/// Where a controller takes the base orientation and angular velocity from.
enum class BaseOrientationSource { kOdometry, kImu };

/// "odometry" or "imu". @throws std::invalid_argument naming the accepted values.
BaseOrientationSource parseBaseOrientationSource(const std::string& source);

/// The messages a task's observation needs, and a line saying which quantity comes from
/// which one.
struct BaseStateNeeds {
  bool odometry = false;  ///< nav_msgs/Odometry
  bool imu = false;       ///< sensor_msgs/Imu
  std::string description;  ///< e.g. "base_height from nav_msgs/Odometry pose.pose.position.z, ..."
};

/// What `task`'s observation reads of the base. Healthy bounds are not read (a deployed
/// controller does not terminate episodes).
/// @throws std::invalid_argument if the observation reads contact forces, the base
///         quaternion in MuJoCo's sign, or the world-frame base velocity (none of which a
///         robot's estimator gives).
BaseStateNeeds baseStateNeeds(const Task& task, BaseOrientationSource source);

/// When a joint state can be answered: once each base message it needs is stamped no more
/// than `max_lag` before it (either may arrive first: they travel on separate connections).
/// A joint state waits (is pending) for at most `timeout` after its receipt; a base source
/// whose last good message was received more than `timeout` ago is stale.
class BaseStateSync {
 public:
  BaseStateSync() = default;
  /// @param odometry_name, imu_name what the messages are called in stale() (e.g.
  ///        "nav_msgs/Odometry on /odom").
  /// @param max_lag seconds a base message may be stamped before its joint state (> 0).
  /// @param timeout seconds a joint state may wait, and a base message may age (> 0).
  BaseStateSync(const BaseStateNeeds& needs, std::string odometry_name, std::string imu_name,
                double max_lag, double timeout);

  const BaseStateNeeds& needs() const { return needs_; }
  /// True when the observation reads the base (else every joint state is answered at once).
  bool active() const { return needs_.odometry || needs_.imu; }

  /// A good Odometry (Imu) message stamped `stamp`, received at `received`.
  void odometryReceived(double stamp, double received) { mark(stamp, received, &odometry_); }
  void imuReceived(double stamp, double received) { mark(stamp, received, &imu_); }

  /// A joint state stamped `stamp`, received at `received`, waits for its base state (in
  /// place of any earlier one).
  void hold(double stamp, double received);
  bool pending() const { return pending_; }
  /// True (and no longer pending) when the pending joint state is to be answered now: each
  /// needed message stamped at or after its stamp - max_lag. A pending state older than
  /// `timeout` at `now` is dropped (false, no longer pending).
  bool takeReady(double now);

  /// Empty, or why the base state cannot be used at `now`: a needed message never
  /// arrived ("no good ... yet"), or its last good one is older than `timeout`.
  std::string stale(double now) const;
  /// True while a needed message has never arrived.
  bool waitingForFirst() const {
    return (needs_.odometry && !odometry_.have) || (needs_.imu && !imu_.have);
  }

 private:
  /// One message stream.
  struct Source {
    bool have = false;     ///< a good message arrived
    double stamp = 0.0;    ///< its stamp (s)
    double received = 0.0; ///< its receipt time (s)
  };
  static void mark(double stamp, double received, Source* source);
  std::string staleSource(bool needed, const Source& source, const std::string& name,
                          double now) const;

  BaseStateNeeds needs_;
  std::string odometry_name_;
  std::string imu_name_;
  double max_lag_ = 0.0;
  double timeout_ = 0.0;
  Source odometry_;
  Source imu_;
  bool pending_ = false;
  double pending_stamp_ = 0.0;
  double pending_received_ = 0.0;
};

}  // namespace trpo_ros
