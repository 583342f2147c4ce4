#pragma once
/// @file robustness_evaluation.h
/// A trained policy's mean-action return in worlds that are not its model: the cells of
/// a robustness grid (robustness_grid.h), each a task whose sim-to-real knobs
/// (robustness_spec.h) are set to fixed values, evaluated over several episodes on every
/// core. What `./trpo evaluate` (trpo_evaluate) runs.
///
/// Seeds: episode e of every cell resets from the environment's generator seeded (seed,
/// stream e), so every number depends only on (policy, task, cell, seed, episodes), never
/// on the number of threads; cells without draws at reset (the nominal cell) start from the
/// same states (a cell with sim-to-real terms draws them first, environment.h).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/sim/robustness_grid.h"
#include "trpo_ros/sim/task.h"

namespace trpo_ros {

/// Seconds between two pushes of the `push` knob (the first one this long after reset).
constexpr double kPushIntervalSeconds = 2.0;

/// The observation_noise knob's scale at level 1 for one observation entry, in the entry's
/// units, uniform U(-scale, scale): the published tool kits' (legged_gym's noise_scales):
/// joint_position 0.01 (rad or m); joint_velocity 7.5 % of the entry's clip (legged_gym's
/// 1.5 rad/s is 7.5 % of the 20 rad/s its velocity normaliser maps to 1; the hopper's and
/// walker's clip of 10 gives 0.75 rad/s or m/s), 1.5 without a clip; base_linear_velocity
/// 0.1 m/s, base_angular_velocity 0.2 rad/s, base_orientation 0.05 (gravity components;
/// quaternion components alike), base_height 0.01 m, base_tilt 0.05 rad; 0 for
/// contact_force and last_action (no noise).
double observationNoiseScale(const ObservationEntry& entry);

/// `task` in the world of `world`: its own randomization, observation noise, action delay
/// and pushes are replaced by the world's fixed values (a knob at its nominal value adds
/// nothing), the model and observation unchanged. Pushes kick `push_body` (push_body empty:
/// rootBody()).
Task perturbedTask(const Task& task, const WorldPerturbation& world,
                   const std::string& push_body = "");

/// The robot's root body in `task`'s model: the child of the world with the largest subtree
/// mass. @throws ModelError if the model does not load.
std::string rootBody(const Task& task);

/// @throws std::invalid_argument if `policy` cannot drive `task`: another task name, or an
/// observation, action or joint list that differs (the message names both).
void checkPolicyFitsTask(const PolicyFileContents& policy, const Task& task);

/// What one cell gave.
struct CellResult {
  std::vector<double> returns;  ///< undiscounted return per episode
  std::vector<int> steps;       ///< environment steps per episode
  int falls = 0;                ///< episodes that terminated (a healthy bound) before the limit
  int diverged = 0;             ///< of the falls, those whose simulation blew up (StepResult)

  double mean() const;
  double std() const;  ///< population standard deviation over episodes
  double min() const;
};

/// Episodes `episodes` of the policy's mean action in perturbedTask(task, world).
CellResult evaluateCell(const PolicyFileContents& policy, const Task& task,
                        const WorldPerturbation& world, int episodes, std::uint64_t seed,
                        const std::string& push_body = "");

struct GridEvaluation {
  int episodes = 5;           ///< per cell, >= 1
  std::uint64_t seed = 0;
  int threads = 1;            ///< >= 1; the results do not depend on it
  std::string push_body;      ///< empty: rootBody()
};

/// Every cell (results in cell order) on `settings.threads` threads; `progress` (if set)
/// is called after each cell with its index and result, under a lock.
/// @throws std::invalid_argument for episodes or threads < 1; the first error of a cell.
std::vector<CellResult> evaluateGrid(
    const PolicyFileContents& policy, const Task& task, const std::vector<GridCell>& cells,
    const GridEvaluation& settings,
    const std::function<void(std::size_t, const CellResult&)>& progress = nullptr);

/// CSV of a grid's results: header, then one line per cell (its index, what it sweeps,
/// every knob, episodes, mean, std and min return, falls, mean steps, mean / nominal mean,
/// diverged episodes).
std::string robustnessCsv(const std::vector<GridCell>& cells,
                          const std::vector<CellResult>& results);

}  // namespace trpo_ros
