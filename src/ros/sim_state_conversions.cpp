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

// SimSnapshot and SimState name their fields alike: one list copies either way.
template <typename From, typename To>
void copyFields(const From& from, To* to) {
  to->task = from.task;
  to->time = from.time;
  to->qpos = from.qpos;
  to->qvel = from.qvel;
  to->act = from.act;
  to->ctrl = from.ctrl;
  to->qacc_warmstart = from.qacc_warmstart;
  to->mocap_pos = from.mocap_pos;
  to->mocap_quat = from.mocap_quat;
  to->rng_state = from.rng_state;
  to->episode_step = from.episode_step;
  to->observation = from.observation;
  to->randomization = from.randomization;
  to->action_delay_steps = from.action_delay_steps;
  to->queued_commands = from.queued_commands;
  to->command_due_steps = from.command_due_steps;
  to->pd_targets = from.pd_targets;
  to->observation_history = from.observation_history;
  to->last_action = from.last_action;
  to->push_next = from.push_next;
  to->push_remaining = from.push_remaining;
  to->push_force = from.push_force;
  to->observation_delay_steps = from.observation_delay_steps;
  to->delayed_readings = from.delayed_readings;
}

}  // namespace

SimState toMsg(const SimSnapshot& state) {
  SimState msg;
  copyFields(state, &msg);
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
  copyFields(msg, &state);
  return state;
}

}  // namespace trpo_ros
