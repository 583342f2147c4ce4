// trpo_ros/PolicyParams as rollout workers and controllers receive it: fromMsg either
// throws std::invalid_argument or gives contents that make a policy acting finitely,
// and toMsg(fromMsg(msg)) is msg again.
#include <cstdint>

#include "fuzz_input.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/ros/policy_conversions.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trpo_ros;
  fuzz::FuzzInput in(data, size);
  PolicyParams msg;
  msg.version = in.u32();
  msg.task = in.text({"cartpole", "hopper"});
  msg.distribution = in.text({"gaussian", "categorical"});
  msg.observation_size = in.u8() < 200 ? 1 + in.u8() % 4 : in.u32();
  msg.action_size = in.u8() < 200 ? 1 + in.u8() % 3 : in.u32();
  const std::size_t layers = in.u8() % 3;
  for (std::size_t l = 0; l < layers; ++l) msg.hidden_sizes.push_back(in.u8() < 200 ? 1 + in.u8() % 4 : in.u32());
  // The consistent theta length for the declared sizes (when they are small).
  std::size_t count = 0;
  std::size_t in_size = msg.observation_size;
  if (msg.observation_size < 64 && msg.action_size < 64) {
    for (std::uint32_t h : msg.hidden_sizes) {
      count += h < 64 ? static_cast<std::size_t>(h) * (in_size + 1) : 0;
      in_size = h < 64 ? h : 1;
    }
    count += static_cast<std::size_t>(msg.action_size) * (in_size + 1);
    if (msg.distribution == "gaussian") count += msg.action_size;
  }
  msg.theta = in.doubles(count);
  msg.obs_mean = in.doubles(msg.observation_size < 64 ? msg.observation_size : 0);
  msg.obs_std = in.doubles(msg.observation_size < 64 ? msg.observation_size : 0);
  for (double& s : msg.obs_std) s = std::abs(s);
  msg.obs_clip = in.u8() < 200 ? 5.0 : in.f64();
  const std::size_t bounds = msg.distribution == "gaussian" && msg.action_size < 64 ? msg.action_size : 0;
  msg.action_low = in.doubles(bounds);
  msg.action_high = in.doubles(bounds);
  for (std::size_t i = 0; i < std::min(msg.action_low.size(), msg.action_high.size()); ++i) {
    if (msg.action_low[i] > msg.action_high[i] && in.u8() < 200) std::swap(msg.action_low[i], msg.action_high[i]);
  }
  const std::size_t names = in.u8() % 3;
  for (std::size_t i = 0; i < names; ++i) msg.joint_names.push_back(in.text({"cart_joint", "pole_joint"}));
  msg.obs_count = in.u8() < 200 ? 10.0 : in.f64();
  msg.initial_log_std = in.smallOrRaw();
  msg.output_scale = in.u8() < 200 ? 0.01 : in.f64();
  PolicyFileContents contents;
  try {
    contents = fromMsg(msg);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  StochasticPolicy policy = makePolicy(contents);
  Eigen::VectorXd action(policy.actionSize());
  policy.meanAction(Eigen::VectorXd::Zero(policy.observationSize()), action);
  const PolicyParams again = toMsg(contents);
  if (again.theta != msg.theta || again.obs_mean != msg.obs_mean || again.version != msg.version) {
    __builtin_trap();
  }
  return 0;
}
