#include "trpo_ros/ros/stand_in.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace trpo_ros {
namespace {

// Noise stream of the stand-in's sensors: apart from the environment's reset stream.
constexpr std::uint64_t kSensorStream = 0x73656e73ULL;  // "sens"

void require(bool ok, const std::string& name, double value, const std::string& range) {
  if (!ok) {
    throw std::invalid_argument("~" + name + " must be " + range + ", got " +
                                std::to_string(value));
  }
}

}  // namespace

void StandInSettings::check() const {
  // The model knobs share the evaluator's domains (robustness_grid.h), maximum included.
  const auto knob = [](const std::string& name, const std::string& key, double value,
                       bool scale, const std::string& unit) {
    const double top = knobMaximum(key);
    std::ostringstream range;
    range << (scale ? "> 0" : ">= 0" + unit) << " and at most " << top << unit;
    require(std::isfinite(value) && (scale ? value > 0.0 : value >= 0.0) && value <= top, name,
            value, range.str());
  };
  knob("mass_scale", "mass_scale", mass_scale, true, "");
  knob("friction_scale", "friction_scale", friction_scale, true, "");
  knob("motor_strength", "motor_strength", motor_strength, true, "");
  knob("command_delay", "action_delay", command_delay, false, " s");
  knob("push", "push", push, false, " m/s");
  knob("joint_state_delay", "action_delay", joint_state_delay, false, " s");
  require(std::isfinite(joint_position_noise) && joint_position_noise >= 0.0,
          "joint_position_noise", joint_position_noise, ">= 0 (rad or m)");
  require(std::isfinite(joint_velocity_noise) && joint_velocity_noise >= 0.0,
          "joint_velocity_noise", joint_velocity_noise, ">= 0 (rad/s or m/s)");
}

WorldPerturbation StandInSettings::world() const {
  WorldPerturbation world;
  world.mass_scale = mass_scale;
  world.friction_scale = friction_scale;
  world.motor_strength = motor_strength;
  world.action_delay = command_delay;
  world.push = push;
  return world;
}

StandInSensors::StandInSensors(double position_noise, double velocity_noise, int delay_steps,
                               std::uint64_t seed)
    : position_noise_(position_noise),
      velocity_noise_(velocity_noise),
      delay_steps_(delay_steps),
      rng_(seed, kSensorStream) {
  if (!(position_noise >= 0.0) || !(velocity_noise >= 0.0) || delay_steps < 0) {
    throw std::invalid_argument("StandInSensors: noise and delay must be >= 0");
  }
}

StandInSensors::Measurement StandInSensors::measure(const Measurement& measurement) {
  sensor_msgs::JointState& joints = *measurement.joints;
  if (position_noise_ > 0.0) {
    for (double& q : joints.position) q += rng_.uniform(-position_noise_, position_noise_);
  }
  if (velocity_noise_ > 0.0) {
    for (double& v : joints.velocity) v += rng_.uniform(-velocity_noise_, velocity_noise_);
  }
  pending_.push_back(measurement);
  while (pending_.size() > static_cast<std::size_t>(delay_steps_) + 1) pending_.pop_front();
  return pending_.front();
}

}  // namespace trpo_ros
