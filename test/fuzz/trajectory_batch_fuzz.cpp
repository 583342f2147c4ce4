// trpo_ros/TrajectoryBatch as the learner receives it: fromMsg, checkShape and the
// screening (experience_screen.h) either throw std::invalid_argument or accept a batch
// that the trainer's own checks accept too (Trainer::update's validation, run on a copy).
#include <cstdint>

#include "fuzz_input.h"
#include "trpo_ros/core/experience_screen.h"
#include "trpo_ros/core/trainer.h"
#include "trpo_ros/ros/batch_conversions.h"

namespace {

trpo_ros::PolicyArchitecture architecture() {
  trpo_ros::PolicyArchitecture a;
  a.distribution = "gaussian";
  a.observation_size = 3;
  a.action_size = 2;
  a.hidden_sizes = {4};
  return a;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trpo_ros;
  static const trpo_ros::TrainerSettings settings = [] {
    TrainerSettings s;
    s.value_function.hidden_sizes = {4};
    s.value_function.epochs = 1;
    s.trpo.cg_iterations = 2;
    return s;
  }();
  static const Trainer fresh(architecture(), settings, 1);
  static const ExperienceBounds bounds = [] {
    ExperienceBounds b;
    b.observation = Eigen::VectorXd::Constant(3, 1e10);
    b.reward = 1e3;
    b.episode_return = 1e6;
    b.q = 1e5;
    return b;
  }();
  fuzz::FuzzInput in(data, size);
  TrajectoryBatch msg;
  msg.policy_version = in.u8() % 2;
  msg.request_id = in.u32();
  msg.worker = in.text({"/rollout_0"});
  msg.task = in.text({"cartpole"});
  msg.observation_size = in.u8() < 200 ? 3 : in.u32();
  msg.action_size = in.u8() < 200 ? 2 : in.u32();
  msg.distribution_size = in.u8() < 200 ? 4 : in.u32();
  msg.simulator_steps = in.u64();
  msg.num_steps = in.u8() % 32;
  const std::size_t n = msg.num_steps;
  msg.observations = in.doubles(n * 3);
  msg.actions = in.doubles(n * 2);
  msg.rewards = in.doubles(n);
  msg.distributions = in.doubles(n * 4);
  const std::size_t segments = in.length(n > 0 ? 1 + in.u8() % 3 : 0);
  std::uint32_t end = 0;
  for (std::size_t i = 0; i < segments; ++i) {
    end = (i + 1 == segments) ? static_cast<std::uint32_t>(n) : end + 1 + in.u8() % 4;
    if (in.u8() > 240) end = in.u32();
    msg.segment_ends.push_back(end);
    msg.segment_terminal.push_back(in.u8() % 3 == 0 ? 1 : (in.u8() > 250 ? 7 : 0));
  }
  msg.final_observations = in.doubles(segments * 3);
  msg.episode_returns = in.doubles(in.u8() % 3);
  if (in.u8() > 200) {
    msg.vine_states = in.u8() % 4;
    msg.vine_actions_per_state = in.u8() % 3;
    const std::size_t s = msg.vine_states, k = msg.vine_actions_per_state;
    msg.vine_observations = in.doubles(s * 3);
    msg.vine_actions = in.doubles(s * k * 2);
    msg.vine_distributions = in.doubles(s * 4);
    msg.vine_q = in.doubles(s * k);
  }
  // Half the time the behaviour distributions are made the policy's own, so the fuzzer
  // also gets past the screening into the update.
  const bool genuine_distributions = in.u8() & 1;
  ExperienceBatch batch;
  try {
    batch = fromMsg(msg);
    const StochasticPolicy& policy = fresh.policy();
    Eigen::MatrixXd normalized;
    if (genuine_distributions && batch.paths.observations.rows() == 3 &&
        batch.paths.distributions.rows() == 4) {
      policy.normalizer().normalizeBatch(batch.paths.observations, &normalized);
      policy.distributions(policy.theta(), normalized, &batch.paths.distributions);
    }
    if (genuine_distributions && batch.vine.observations.rows() == 3 &&
        batch.vine.distributions.rows() == 4) {
      policy.normalizer().normalizeBatch(batch.vine.observations, &normalized);
      policy.distributions(policy.theta(), normalized, &batch.vine.distributions);
    }
    BatchShape shape;
    shape.observation_size = 3;
    shape.action_size = 2;
    shape.distribution_size = 4;
    checkShape(msg, shape);
    screenExperience(batch, fresh.policy(), bounds);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  // Accepted: the update must either succeed with a finite state or throw
  // std::invalid_argument leaving the trainer unchanged.
  Trainer trainer = fresh;
  batch.policy_version = 0;
  try {
    trainer.update({batch});
  } catch (const std::invalid_argument&) {
    if (trainer.checkpointBytes() != fresh.checkpointBytes()) __builtin_trap();
  }
  return 0;
}
