#include "trpo_ros/ros/sim_state_conversions.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "trpo_ros/sim/random.h"

namespace trpo_ros {
namespace {

void checkFinite(const std::vector<double>& values, const char* field) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw std::invalid_argument(std::string("SimState message: ") + field + "[" +
                                  std::to_string(i) + "] is not finite (" +
                                  std::to_string(values[i]) + ")");
    }
  }
}

}  // namespace

SimState toMsg(const SimSnapshot& state) {
  SimState msg;
  msg.task = state.task;
  msg.time = state.time;
  msg.qpos = state.qpos;
  msg.qvel = state.qvel;
  msg.act = state.act;
  msg.ctrl = state.ctrl;
  msg.qacc_warmstart = state.qacc_warmstart;
  msg.mocap_pos = state.mocap_pos;
  msg.mocap_quat = state.mocap_quat;
  msg.rng_state = state.rng_state;
  msg.episode_step = state.episode_step;
  msg.observation = state.observation;
  msg.randomization = state.randomization;
  msg.action_delay_steps = state.action_delay_steps;
  msg.queued_commands = state.queued_commands;
  msg.command_due_steps = state.command_due_steps;
  msg.pd_targets = state.pd_targets;
  msg.observation_history = state.observation_history;
  msg.last_action = state.last_action;
  msg.push_next = state.push_next;
  msg.push_remaining = state.push_remaining;
  msg.push_force = state.push_force;
  msg.observation_delay_steps = state.observation_delay_steps;
  msg.delayed_readings = state.delayed_readings;
  return msg;
}

SimSnapshot fromMsg(const SimState& msg) {
  if (!std::isfinite(msg.time)) {
    throw std::invalid_argument("SimState message: time is not finite");
  }
  checkFinite(msg.qpos, "qpos");
  checkFinite(msg.qvel, "qvel");
  checkFinite(msg.act, "act");
  checkFinite(msg.ctrl, "ctrl");
  checkFinite(msg.qacc_warmstart, "qacc_warmstart");
  checkFinite(msg.mocap_pos, "mocap_pos");
  checkFinite(msg.mocap_quat, "mocap_quat");
  checkFinite(msg.observation, "observation");
  checkFinite(msg.randomization, "randomization");
  checkFinite(msg.queued_commands, "queued_commands");
  checkFinite(msg.pd_targets, "pd_targets");
  checkFinite(msg.observation_history, "observation_history");
  checkFinite(msg.last_action, "last_action");
  checkFinite(msg.push_force, "push_force");
  checkFinite(msg.delayed_readings, "delayed_readings");
  if (msg.rng_state.size() != static_cast<std::size_t>(Rng::kStateWords)) {
    throw std::invalid_argument("SimState message: rng_state has " +
                                std::to_string(msg.rng_state.size()) + " words, expected " +
                                std::to_string(Rng::kStateWords));
  }
  SimSnapshot state;
  state.task = msg.task;
  state.time = msg.time;
  state.qpos = msg.qpos;
  state.qvel = msg.qvel;
  state.act = msg.act;
  state.ctrl = msg.ctrl;
  state.qacc_warmstart = msg.qacc_warmstart;
  state.mocap_pos = msg.mocap_pos;
  state.mocap_quat = msg.mocap_quat;
  state.rng_state = msg.rng_state;
  state.episode_step = msg.episode_step;
  state.observation = msg.observation;
  state.randomization = msg.randomization;
  state.action_delay_steps = msg.action_delay_steps;
  state.queued_commands = msg.queued_commands;
  state.command_due_steps = msg.command_due_steps;
  state.pd_targets = msg.pd_targets;
  state.observation_history = msg.observation_history;
  state.last_action = msg.last_action;
  state.push_next = msg.push_next;
  state.push_remaining = msg.push_remaining;
  state.push_force = msg.push_force;
  state.observation_delay_steps = msg.observation_delay_steps;
  state.delayed_readings = msg.delayed_readings;
  return state;
}

}  // namespace trpo_ros
