#pragma once
/// @file stand_in.h
/// simulator_node as a stand-in for a robot that is not the model: the world it simulates
/// (model scales, command latency, pushes: StandInSettings::world(), applied through the
/// task's sim-to-real knobs, robustness_evaluation.h) and the sensors it publishes through
/// (StandInSensors: noise on the joint states, then a delay), so `./trpo deploy` on a
/// perturbed stand-in drives the real deploy path. Everything the node publishes is the
/// simulator's doing: policy_node adds nothing.

#include <cstdint>
#include <deque>
#include <string>

#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>

#include "trpo_ros/sim/random.h"
#include "trpo_ros/sim/robustness_grid.h"

namespace trpo_ros {

/// simulator_node's stand-in parameters (private namespace); every default is the exact,
/// noiseless, immediate model.
struct StandInSettings {
  double mass_scale = 1.0;         ///< ~mass_scale: every body's mass and inertia x this (> 0)
  double friction_scale = 1.0;     ///< ~friction_scale: every geom's sliding friction x this (> 0)
  double motor_strength = 1.0;     ///< ~motor_strength: every actuator's gear x this (> 0)
  double command_delay = 0.0;      ///< ~command_delay (s, >= 0): a command takes effect this
                                   ///< much later (resolved to MuJoCo steps)
  double push = 0.0;               ///< ~push (m/s, >= 0): kicks of the root body, U(-v, v)
                                   ///< per horizontal axis every 2 s
  double joint_state_delay = 0.0;  ///< ~joint_state_delay (s, >= 0): joint states (and odom,
                                   ///< imu) are published this much after they are measured,
                                   ///< resolved to environment steps, stamped when measured
  /// ~joint_position_noise (rad or m, >= 0): U(-a, a) added to each published position.
  double joint_position_noise = 0.0;
  /// ~joint_velocity_noise (rad/s or m/s, >= 0): U(-a, a) added to each published velocity.
  double joint_velocity_noise = 0.0;

  /// @throws std::invalid_argument naming the parameter and its range.
  void check() const;
  /// True when the world differs from the model (a scale, the command delay, pushes).
  bool changesWorld() const { return !world().isNominal(); }
  /// The simulated world: scales, command delay as action_delay, pushes; no observation noise
  /// (the sensors' is StandInSensors').
  WorldPerturbation world() const;
};

/// The stand-in's sensors: each measurement (the joint state and, for a floating base, the
/// odometry and imu of the same instant) gets its noise, then waits `delay_steps`
/// measurements before it is published. After clear() (a reset or set_state: the
/// robot's sensors restart) the first measurement is repeated until the delay has passed.
class StandInSensors {
 public:
  struct Measurement {
    sensor_msgs::JointStatePtr joints;
    nav_msgs::OdometryPtr odometry;  ///< null without a floating base
    sensor_msgs::ImuPtr imu;         ///< null without a floating base
  };

  /// Noise half-widths of positions (m, rad) and velocities (m/s, rad/s), >= 0; noise drawn
  /// from Rng(seed, stream "sensors").
  StandInSensors(double position_noise, double velocity_noise, int delay_steps,
                 std::uint64_t seed);

  /// Adds the noise to `measurement.joints` in place and returns what is due now: the
  /// measurement delay_steps earlier (the same objects as given then).
  Measurement measure(const Measurement& measurement);
  void clear() { pending_.clear(); }
  int delaySteps() const { return delay_steps_; }

 private:
  double position_noise_;
  double velocity_noise_;
  int delay_steps_;
  Rng rng_;
  std::deque<Measurement> pending_;
};

}  // namespace trpo_ros
