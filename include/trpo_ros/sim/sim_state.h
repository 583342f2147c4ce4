#pragma once
/// @file sim_state.h
/// Everything that determines a simulation's future, field for field as
/// msg/SimState.msg: restoring it and replaying the same controls gives a bit-identical
/// trajectory (Environment::snapshot / Environment::restore).

#include <cstdint>
#include <string>
#include <vector>

namespace trpo_ros {

struct SimSnapshot {
  std::string task;                     ///< task name; restore checks it
  double time = 0.0;                    ///< simulated seconds
  std::vector<double> qpos;             ///< nq joint positions (m, rad)
  std::vector<double> qvel;             ///< nv joint velocities (m/s, rad/s)
  std::vector<double> act;              ///< na actuator activations
  std::vector<double> ctrl;             ///< nu controls last applied
  std::vector<double> qacc_warmstart;   ///< nv, the constraint solver's warm start
  std::vector<double> mocap_pos;        ///< 3 * nmocap
  std::vector<double> mocap_quat;       ///< 4 * nmocap
  std::vector<std::uint64_t> rng_state; ///< the task's reset-noise generator, 4 words
  std::uint32_t episode_step = 0;       ///< environment steps since the last reset
};

}  // namespace trpo_ros
