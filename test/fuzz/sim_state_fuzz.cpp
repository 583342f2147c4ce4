// trpo_ros/SimState as ~set_state receives it: fromMsg and Environment::restore either
// throw std::invalid_argument (leaving the simulation as it was) or restore a state
// that steps without error. The first byte picks the nominal hopper or a hopper with every
// sim-to-real term and observation memory (test/sim/data/hopper_sim_to_real.yaml: model
// draws, delay queues, pushes, history), whose fields are then fuzzed too.
#include <cstdint>

#include "fuzz_input.h"
#include "trpo_ros/ros/sim_state_conversions.h"
#include "trpo_ros/sim/environment.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trpo_ros;
  static Environment* nominal = [] {
    EnvironmentSettings settings;
    settings.task = "hopper";
    return new Environment(settings);
  }();
  static Environment* robust = [] {
    EnvironmentSettings settings;
    settings.task_file = TRPO_SOURCE_DIR "/test/sim/data/hopper_sim_to_real.yaml";
    return new Environment(settings);
  }();
  fuzz::FuzzInput in(data, size);
  Environment* environment = (in.u8() & 1) ? robust : nominal;
  environment->reset();
  // A few steps: commands queued, history filled.
  for (int i = 0; i < 3; ++i) environment->step(Eigen::VectorXd::Constant(environment->actionSize(), 0.5));
  const SimSnapshot before = environment->snapshot();
  SimState msg;
  msg.task = in.text({"hopper", "hopper_sim_to_real", "cartpole"});
  msg.time = in.smallOrRaw();
  msg.qpos = in.doubles(before.qpos.size());
  msg.qvel = in.doubles(before.qvel.size());
  msg.act = in.doubles(before.act.size());
  msg.ctrl = in.doubles(before.ctrl.size());
  msg.qacc_warmstart = in.doubles(before.qacc_warmstart.size());
  msg.mocap_pos = in.doubles(before.mocap_pos.size());
  msg.mocap_quat = in.doubles(before.mocap_quat.size());
  msg.rng_state.resize(in.length(before.rng_state.size()));
  for (auto& word : msg.rng_state) word = in.u8() < 250 ? in.u64() : 0;
  msg.episode_step = in.u8() < 200 ? before.episode_step + in.u8() % 8 : in.u32();
  msg.observation = in.doubles(before.observation.size());
  msg.randomization = in.doubles(before.randomization.size());
  msg.action_delay_steps = in.u8() < 200 ? before.action_delay_steps : in.u32();
  msg.queued_commands = in.doubles(before.queued_commands.size());
  msg.command_due_steps.resize(in.length(before.command_due_steps.size()));
  for (std::size_t k = 0; k < msg.command_due_steps.size(); ++k) {
    msg.command_due_steps[k] = in.u8() < 200 && k < before.command_due_steps.size()
                                   ? before.command_due_steps[k] + in.u8() % 4
                                   : in.u32();
  }
  msg.pd_targets = in.doubles(before.pd_targets.size());
  msg.observation_history = in.doubles(before.observation_history.size());
  msg.last_action = in.doubles(before.last_action.size());
  msg.push_next.resize(in.length(before.push_next.size()));
  for (auto& step : msg.push_next) step = in.u8() < 200 ? before.episode_step * 4 + in.u8() : in.u32();
  msg.push_remaining.resize(in.length(before.push_remaining.size()));
  for (auto& steps : msg.push_remaining) steps = in.u8() % 8;
  msg.push_force = in.doubles(before.push_force.size());
  msg.observation_delay_steps = in.u8() < 200 ? before.observation_delay_steps : in.u32();
  msg.delayed_readings = in.doubles(before.delayed_readings.size());
  try {
    environment->restore(fromMsg(msg));
  } catch (const std::invalid_argument&) {
    const SimSnapshot after = environment->snapshot();
    if (after.qpos != before.qpos || after.qvel != before.qvel || after.time != before.time ||
        after.randomization != before.randomization || after.observation != before.observation ||
        after.queued_commands != before.queued_commands || after.push_next != before.push_next ||
        after.observation_history != before.observation_history) {
      __builtin_trap();  // a rejected state changed the simulation
    }
    return 0;
  }
  Eigen::VectorXd action = Eigen::VectorXd::Zero(environment->actionSize());
  for (int i = 0; i < 3; ++i) {
    for (Eigen::Index j = 0; j < action.size(); ++j) action(j) = in.smallOrRaw();
    if (!action.allFinite()) action.setZero();
    if (environment->step(action).done()) break;
  }
  return 0;
}
