// trpo_ros/SimState as ~set_state receives it: fromMsg and Environment::restore either
// throw std::invalid_argument (leaving the simulation as it was) or restore a state
// that steps without error.
#include <cstdint>

#include "fuzz_input.h"
#include "trpo_ros/ros/sim_state_conversions.h"
#include "trpo_ros/sim/environment.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trpo_ros;
  static Environment* environment = [] {
    EnvironmentSettings settings;
    settings.task = "hopper";
    return new Environment(settings);
  }();
  environment->reset();
  const SimSnapshot before = environment->snapshot();
  fuzz::FuzzInput in(data, size);
  SimState msg;
  msg.task = in.text({"hopper", "cartpole"});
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
  msg.episode_step = in.u32();
  try {
    environment->restore(fromMsg(msg));
  } catch (const std::invalid_argument&) {
    const SimSnapshot after = environment->snapshot();
    if (after.qpos != before.qpos || after.qvel != before.qvel || after.time != before.time) {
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
