// ./trpo bench sampler [--task T | --task-file FILE] [--steps N] [--repeats R] [--policy FILE]
//
// Environment steps per second on one thread, measured side by side in one run:
//   raw      mj_step x frame skip, nothing else, replaying a sampler batch: its random
//            controls (clamped), and at each episode start its start state (qpos, qvel
//            read back from the observation; x, which no observation holds, does not
//            change the motion), so both simulate the same motion;
//   sampler  SinglePathSampler with the policy in the loop
//            (observation, policy, sampling, reward, termination, resets);
//   vine     VineSampler (trunks + branches), simulator steps per second.
// A task with sim-to-real terms (randomization, observation_noise, action_delay,
// perturbation; config/tasks.md) also runs
//   nominal  the same sampler on the same task with those terms off
//            (EnvironmentSettings::nominal), same policy and seed,
// and sim_to_real_cost = 1 - sampler / nominal is what the draws at reset, the sensor
// noise, the delay queue and the pushes cost (the motion differs too: pushes and other
// masses change contacts). The raw loop replays on the model as last drawn, without delay
// or pushes; start states are read from the (noisy) observation.
// The policy is a fresh 64-64 one (random actions: the start of a training), or with
// --policy a trained policy file's, whose motion (contacts, a robot that stays up) costs
// the physics more per step.
// Each is run `repeats` times, interleaved; the best run of each counts (the machine is
// shared, and interference only ever slows a run down). Rates are per second of the
// thread's CPU time (CLOCK_THREAD_CPUTIME_ID), so time spent descheduled while other
// processes run does not count; wall-clock rates are printed beside them.
// Last line: BENCH sampler task=<T> raw_steps_per_s=<x> sampler_steps_per_s=<x> ratio=<x>
// [nominal_steps_per_s=<x> sim_to_real_cost=<x>]

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "command_line.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/sim/samplers.h"

namespace {

// CPU seconds of this thread and wall seconds since construction.
class Stopwatch {
 public:
  Stopwatch() : wall_(std::chrono::steady_clock::now()), cpu_(cpuNow()) {}
  double cpuSeconds() const { return cpuNow() - cpu_; }
  double wallSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_).count();
  }

 private:
  static double cpuNow() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  std::chrono::steady_clock::time_point wall_;
  double cpu_;
};

// Best (highest) rates seen: per CPU second and per wall second.
struct Rate {
  double cpu = 0.0;
  double wall = 0.0;
  void add(double count, const Stopwatch& watch) {
    cpu = std::max(cpu, count / watch.cpuSeconds());
    wall = std::max(wall, count / watch.wallSeconds());
  }
};

constexpr char kUsage[] =
    "usage: ./trpo bench sampler [--task T | --task-file FILE] [--steps N] [--repeats R] "
    "[--policy FILE]\n";

[[noreturn]] void usage(const char* problem) {
  std::fprintf(stderr, "bench sampler: %s\n%s", problem, kUsage);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  namespace tools = trpo_ros::tools;
  std::string task = "hopper";
  int steps = 20000;
  int repeats = 3;
  std::string policy_file;
  std::string task_file;
  tools::po::options_description options("options");
  options.add_options()
      ("task", tools::po::value(&task)->default_value(task), "task")
      ("task-file", tools::po::value(&task_file), "a task file (YAML), instead of --task")
      ("steps", tools::po::value(&steps)->default_value(steps), "environment steps per batch, >= 1")
      ("repeats", tools::po::value(&repeats)->default_value(repeats), "batches, >= 1")
      ("policy", tools::po::value(&policy_file), "a policy file to sample with");
  tools::parseOrExit("bench sampler", kUsage, [&] {
    tools::parseCommandLine(argc, argv, options, kUsage);
    tools::requireAtLeast("--steps", steps, 1);
    tools::requireAtLeast("--repeats", repeats, 1);
  });

  trpo_ros::PolicyFileContents contents;
  if (!policy_file.empty()) {
    try {
      contents = trpo_ros::loadPolicyFile(policy_file);
    } catch (const std::exception& error) {
      usage(error.what());
    }
    if (task_file.empty()) task = contents.task;
  }
  trpo_ros::EnvironmentSettings settings;
  settings.task = task;
  settings.task_file = task_file;
  trpo_ros::EnvironmentSettings nominal_settings = settings;
  nominal_settings.nominal = true;
  std::unique_ptr<trpo_ros::Environment> made;
  try {
    made = std::make_unique<trpo_ros::Environment>(settings);
  } catch (const std::exception& error) {
    usage(error.what());
  }
  trpo_ros::Environment& env = *made;
  task = env.task().name;
  const bool robust = !env.task().robustness.empty();
  if (policy_file.empty()) {
    contents.architecture.distribution = env.isDiscrete() ? "categorical" : "gaussian";
    contents.architecture.observation_size = env.observationSize();
    contents.architecture.action_size = env.isDiscrete() ? env.numActions() : env.controlSize();
    contents.architecture.hidden_sizes = {64, 64};
  }
  trpo_ros::StochasticPolicy policy =
      policy_file.empty() ? trpo_ros::StochasticPolicy(contents.architecture, 1)
                          : trpo_ros::makePolicy(contents);

  trpo_ros::SinglePathSettings path_settings;
  path_settings.num_steps = steps;
  trpo_ros::SinglePathSampler sampler(&env, path_settings);
  std::unique_ptr<trpo_ros::Environment> nominal_env;
  std::unique_ptr<trpo_ros::SinglePathSampler> nominal_sampler;
  if (robust) {
    nominal_env = std::make_unique<trpo_ros::Environment>(nominal_settings);
    nominal_sampler = std::make_unique<trpo_ros::SinglePathSampler>(nominal_env.get(), path_settings);
  }
  trpo_ros::PathBatch batch;
  sampler.sample(&policy, &batch);  // warm-up; its controls and episodes drive the raw loop
  Eigen::MatrixXd controls(env.controlSize(), steps);
  std::vector<char> reset_before(static_cast<std::size_t>(steps), 0);
  for (int t = 0; t < steps; ++t) {
    env.task().controlFromAction(batch.actions.col(t), controls.col(t));
    controls.col(t) = controls.col(t).cwiseMax(env.controlLow()).cwiseMin(env.controlHigh());
  }
  reset_before[0] = 1;
  for (const int end : batch.segment_ends) {
    if (end < steps) reset_before[static_cast<std::size_t>(end)] = 1;
  }
  const std::size_t episodes = batch.segment_ends.size();
  // Start states: every observation entry is an unclipped joint position or velocity at
  // a reset (reset velocities are far below the clip), the rest is qpos0 and zero.
  const trpo_ros::Task& task_definition = env.task();
  Eigen::MatrixXd start_qpos(env.model()->nq, steps), start_qvel(env.model()->nv, steps);
  for (int t = 0; t < steps; ++t) {
    if (!reset_before[static_cast<std::size_t>(t)]) continue;
    start_qpos.col(t) = Eigen::Map<const Eigen::VectorXd>(env.model()->qpos0, env.model()->nq);
    start_qvel.col(t).setZero();
    for (std::size_t i = 0; i < task_definition.observation.size(); ++i) {
      const trpo_ros::ObservationEntry& entry = task_definition.observation[i];
      const bool position = entry.quantity == trpo_ros::Quantity::kJointPosition;
      if (entry.lag > 0 || (!position && entry.quantity != trpo_ros::Quantity::kJointVelocity)) continue;
      const int joint = mj_name2id(env.model(), mjOBJ_JOINT, entry.name.c_str());
      const int index = position ? env.model()->jnt_qposadr[joint] : env.model()->jnt_dofadr[joint];
      (position ? start_qpos : start_qvel)(index, t) = batch.observations(static_cast<Eigen::Index>(i), t);
    }
  }

  trpo_ros::VineSettings vine_settings;
  vine_settings.num_trunks = 2;
  vine_settings.trunk_length = std::max(1, steps / 20);
  vine_settings.q_values_per_batch = std::max(4, steps / 40);
  vine_settings.actions_per_state = env.isDiscrete() ? env.numActions() : 4;
  vine_settings.rollout_length = 100;
  trpo_ros::VineSampler vine(&env, vine_settings);
  trpo_ros::ExperienceBatch vine_batch;

  const mjModel* model = env.model();
  mjData* data = env.data();
  const int frame_skip = env.task().frame_skip;

  // The policy alone, on the batch's observations: its share of a sampler step.
  Eigen::VectorXd noise = Eigen::VectorXd::Zero(policy.noiseSize());
  Eigen::VectorXd distribution(policy.distributionSize()), action(policy.actionSize());
  double best_policy_us = 1e30;

  Rate raw, sampled, vine_rate, nominal;
  trpo_ros::PathBatch nominal_batch;
  for (int r = 0; r < repeats; ++r) {
    {
      const Stopwatch watch;
      for (int t = 0; t < steps; ++t) {
        if (reset_before[static_cast<std::size_t>(t)]) {
          mj_resetData(model, data);
          for (int i = 0; i < model->nq; ++i) data->qpos[i] = start_qpos(i, t);
          for (int i = 0; i < model->nv; ++i) data->qvel[i] = start_qvel(i, t);
        }
        for (int u = 0; u < model->nu; ++u) data->ctrl[u] = controls(u, t);
        for (int k = 0; k < frame_skip; ++k) mj_step(model, data);
      }
      raw.add(steps, watch);
    }
    {
      const Stopwatch watch;
      sampler.sample(&policy, &batch);
      sampled.add(batch.numSteps(), watch);
    }
    if (robust) {
      const Stopwatch watch;
      nominal_sampler->sample(&policy, &nominal_batch);
      nominal.add(nominal_batch.numSteps(), watch);
    }
    {
      const Stopwatch watch;
      for (int t = 0; t < steps; ++t) policy.act(batch.observations.col(t), noise, distribution, action);
      best_policy_us = std::min(best_policy_us, 1e6 * watch.cpuSeconds() / steps);
    }
    {
      const Stopwatch watch;
      vine.sample(&policy, &vine_batch);
      vine_rate.add(static_cast<double>(vine_batch.paths.simulator_steps), watch);
    }
  }
  const double ratio = sampled.cpu / raw.cpu;
  std::printf("task %s, %d environment steps per run (frame skip %d), best of %d runs, one thread\n",
              task.c_str(), steps, frame_skip, repeats);
  std::printf("raw MuJoCo (mj_step x %d, replaying the sampler's %zu episodes): %.0f env steps per CPU s (%.0f per wall s)\n",
              frame_skip, episodes, raw.cpu, raw.wall);
  std::printf("single-path sampler (%s): %.0f env steps per CPU s (%.0f per wall s)\n",
              policy_file.empty() ? "fresh 64-64 tanh policy" : policy_file.c_str(), sampled.cpu,
              sampled.wall);
  std::printf("of which the policy (act: normalise, 64-64 tanh network, sample): %.2f us per step\n",
              best_policy_us);
  std::printf("vine sampler (%d trunks x %d, %d states x %d branches x %d steps): %.0f simulator steps per CPU s (%.0f per wall s)\n",
              vine_settings.num_trunks, vine_settings.trunk_length, vine.numStates(),
              vine_settings.actions_per_state, vine_settings.rollout_length, vine_rate.cpu, vine_rate.wall);
  if (robust) {
    std::printf("nominal sampler (the same task, sim-to-real terms off): %.0f env steps per CPU s (%.0f per wall s)\n",
                nominal.cpu, nominal.wall);
  }
  std::printf("BENCH sampler task=%s raw_steps_per_s=%.0f sampler_steps_per_s=%.0f ratio=%.3f",
              task.c_str(), raw.cpu, sampled.cpu, ratio);
  if (robust) {
    std::printf(" nominal_steps_per_s=%.0f sim_to_real_cost=%.3f", nominal.cpu, 1.0 - sampled.cpu / nominal.cpu);
  }
  std::printf("\n");
  return 0;
}
