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
  // A task's sim-to-real terms and observation memory (all empty / 0 for a task without):
  std::vector<double> observation;      ///< the observation as given (noisy, with memory)
  std::vector<double> randomization;    ///< this episode's model draws (domain_randomization.h)
  std::uint32_t action_delay_steps = 0; ///< MuJoCo steps a command waits
  std::vector<double> queued_commands;  ///< commands given, not yet acting: nu each, oldest first
  std::vector<std::uint32_t> command_due_steps;  ///< MuJoCo step (since reset) each acts at
  std::vector<double> pd_targets;       ///< position mode: the PD targets in effect (m, rad)
  std::vector<double> observation_history;  ///< remembered frames, newest first
  std::vector<double> last_action;      ///< the last command (action units)
  std::vector<std::uint32_t> push_next;       ///< per perturbation term: MuJoCo step of the next push
  std::vector<std::uint32_t> push_remaining;  ///< per term: MuJoCo steps its push still acts
  std::vector<double> push_force;       ///< per term: its force (N, world x, y, z)
  std::uint32_t observation_delay_steps = 0;  ///< environment steps the sensors' readings lag
  std::vector<double> delayed_readings; ///< the readings kept for that, newest first
};

/// Checks the entries of SimState field `field` (e.g. "qvel") before a restore.
/// @throws std::invalid_argument "SimState.<field>: non-finite entry".
void checkFiniteEntries(const char* field, const std::vector<double>& values);

}  // namespace trpo_ros
