#pragma once
/// @file robustness_grid.h
/// The grid of worlds a policy is evaluated in (`./trpo evaluate`, trpo_evaluate): sweeps
/// `KEY=LOW:HIGH:N` of the knobs below, each swept alone around the nominal world (plus
/// the nominal cell), or their full product. ROS-free and MuJoCo-free: plain data.
///
/// Knobs (the nominal world: 1, 1, 1, 0, 0, 0), each at most knobMaximum():
///   mass_scale         every body's mass and inertia x value (> 0)
///   friction_scale     every geom's sliding friction x value (> 0)
///   motor_strength     every actuator's gear x value (> 0; the policy keeps the nominal)
///   action_delay       s: the command takes effect this much later (>= 0)
///   observation_noise  level (>= 0): uniform sensor noise of level x the per-entry scales
///                      of observationNoiseScale() (robustness_evaluation.h)
///   push               m/s (>= 0): velocity kicks of the robot's root body, U(-v, v) per
///                      horizontal world axis, every kPushIntervalSeconds

#include <string>
#include <vector>

namespace trpo_ros {

/// The knob names, in the order above.
const std::vector<std::string>& sweepKeys();

/// The largest value of a knob that still describes a robot (robustness_spec.h): a scale
/// of 100, a delay of 1 s, a noise level of 100, a push of 100 m/s. @throws std::invalid_argument for an unknown key.
double knobMaximum(const std::string& key);

/// One world: each knob's value (nominal by default).
struct WorldPerturbation {
  double mass_scale = 1.0;
  double friction_scale = 1.0;
  double motor_strength = 1.0;
  double action_delay = 0.0;       ///< s
  double observation_noise = 0.0;  ///< level
  double push = 0.0;               ///< m/s

  /// The knob named `key` (one of sweepKeys()). @throws std::invalid_argument otherwise.
  double get(const std::string& key) const;
  void set(const std::string& key, double value);
  bool operator==(const WorldPerturbation& other) const;
  bool isNominal() const { return *this == WorldPerturbation(); }
};

/// `KEY=LOW:HIGH:N`: N evenly spaced values from LOW to HIGH (N = 1: LOW, which must equal
/// HIGH).
struct Sweep {
  std::string key;
  double low = 0.0;
  double high = 0.0;
  int points = 1;

  /// The N values, LOW first and HIGH last (exactly).
  std::vector<double> values() const;
};

/// Parses and checks `KEY=LOW:HIGH:N`. @throws std::invalid_argument naming the problem: an
/// unknown key (listing the known), a value that is not a finite number, LOW > HIGH, N not
/// an integer >= 1, N = 1 with LOW != HIGH, a value outside the knob's domain (scales
/// > 0, the others >= 0, every knob at most knobMaximum()).
Sweep parseSweep(const std::string& text);

/// One cell of the grid: the world and what it varies ("nominal", a knob's name when swept
/// alone, or "product").
struct GridCell {
  std::string swept;
  WorldPerturbation world;
};

/// The cells to evaluate: the nominal cell first, then each sweep's values in order with
/// the other knobs nominal (a value equal to the nominal one is the nominal cell, not
/// repeated); with `product`, instead of the single sweeps, every combination of the
/// sweeps' values (the nominal cell first when it is one of them, and always present).
/// @throws std::invalid_argument for no sweeps or a key swept twice.
std::vector<GridCell> robustnessGrid(const std::vector<Sweep>& sweeps, bool product);

/// Index of the cell with the lowest mean return (the first of equals).
/// @throws std::invalid_argument for an empty list.
std::size_t worstCell(const std::vector<double>& mean_returns);

}  // namespace trpo_ros
