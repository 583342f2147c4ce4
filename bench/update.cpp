/// @file update.cpp
/// `./trpo bench update`: cost of one TRPO update against one plain gradient of the
/// surrogate, side by side on the same batch (paper section 6: "only slightly more
/// expensive than computing the gradient itself"). Hopper-shaped: 25,000 samples,
/// 11 observations, 3 actions, 64-64 tanh Gaussian policy, 10 CG iterations; the
/// Fisher-vector product on 10% of the states and on all of them, in float (the
/// default), and in double for comparison. Single thread; medians over repeats of the
/// thread's CPU time (what one core spends: stable on a shared machine, where wall time
/// also counts waiting for the CPU); the wall-clock medians are printed beside them.
///
/// Before that, the update's steps at the batch sizes people use (--sizes, default 2048,
/// 25000, 100000; median of 3): the surrogate gradient, one Fisher-vector product (float,
/// 10% of the states, and all of them), one line-search try (policy forward, surrogate,
/// KL), the whole trpoUpdate (paper settings: 10% and 10 CG iterations; and
/// config/hopper.yaml's: all states, 15 CG iterations; its wall time on one thread and
/// with fvp_threads 2), the value-function fit
/// (config/hopper.yaml's: 64-64, 10 epochs of 128-sample Adam steps; in float, the
/// default, and in double, with the loss after each) and the batch conversion the
/// learner does per batch (TrajectoryBatch -> ExperienceBatch, fromMsg). Per size one line
///   STEP update samples=<N> grad_ms= fvp_ms= fvp_full_ms= line_search_try_ms= update_ms=
///        update_hopper_ms= update_hopper_wall_ms= update_hopper_2threads_wall_ms=
///        value_fit_ms= value_fit_double_ms= fit_loss= fit_loss_double= value_fit_wall_ms=
///        value_fit_2threads_wall_ms= fit_loss_2threads= convert_ms=
/// (value_function/threads 2: the fit's minibatches in 2 blocks on 2 threads, wall time)
/// and then, per size, the learner's steps around the update with config/hopper.yaml's
/// trainer (wall ms, median of 3): Trainer::update and its three parts, the normaliser
/// merge, screening, the trainer copy the learner updates, the checkpoint's bytes and
/// their atomic write
///   STEP learner samples=<N> update_wall_ms= advantage_ms= policy_ms= value_fit_ms=
///        normalizer_merge_ms= screen_ms= trainer_copy_ms= checkpoint_bytes_ms=
///        checkpoint_write_ms= checkpoint_kib=

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "command_line.h"
#include "trpo_ros/core/experience_screen.h"
#include "trpo_ros/core/fisher.h"
#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/surrogate.h"
#include "trpo_ros/core/trainer.h"
#include "trpo_ros/core/trpo.h"
#include "trpo_ros/core/value_function.h"
#include "trpo_ros/ros/batch_conversions.h"

namespace {

using trpo_ros::FisherSettings;
using trpo_ros::FisherVectorProductF;
using trpo_ros::PolicyArchitecture;
using trpo_ros::StochasticPolicy;
using trpo_ros::TrpoBatch;
using trpo_ros::TrpoSettings;
using trpo_ros::TrpoStats;

constexpr int kSamples = 25000;
constexpr int kRepeats = 7;
constexpr int kStepRepeats = 3;

struct Timing {
  double cpu_ms = 0.0;   ///< median CPU time of this thread
  double wall_ms = 0.0;  ///< median wall-clock time
};

double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

Timing median(const std::function<void()>& run, int repeats = kRepeats) {
  std::vector<double> cpu, wall;
  run();  // warm-up: first-touch of buffers and caches
  for (int i = 0; i < repeats; ++i) {
    const double cpu_start = threadCpuMs();
    const auto wall_start = std::chrono::steady_clock::now();
    run();
    wall.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall_start)
            .count());
    cpu.push_back(threadCpuMs() - cpu_start);
  }
  std::sort(cpu.begin(), cpu.end());
  std::sort(wall.begin(), wall.end());
  return Timing{cpu[repeats / 2], wall[repeats / 2]};
}

/// States from N(0, 1) (what the normaliser outputs), actions sampled from the policy,
/// advantages rewarding actions near a smooth function of the state, standardised.
TrpoBatch hopperBatch(const StochasticPolicy& policy, const Eigen::VectorXd& theta,
                      int samples = kSamples) {
  const int kSamples = samples;
  std::mt19937_64 engine(1);
  std::normal_distribution<double> normal;
  TrpoBatch batch;
  batch.observations.resize(policy.observationSize(), kSamples);
  for (Eigen::Index j = 0; j < batch.observations.size(); ++j) {
    batch.observations.data()[j] = normal(engine);
  }
  policy.distributions(theta, batch.observations, &batch.old_distributions);
  batch.actions.resize(policy.actionSize(), kSamples);
  batch.advantages.resize(kSamples);
  Eigen::VectorXd noise(policy.noiseSize());
  for (int j = 0; j < kSamples; ++j) {
    for (int i = 0; i < noise.size(); ++i) noise(i) = normal(engine);
    policy.distribution().sample(batch.old_distributions.col(j), noise, batch.actions.col(j));
    const Eigen::Vector3d target = batch.observations.col(j).head<3>().array().tanh();
    batch.advantages(j) = -(batch.actions.col(j) - target).squaredNorm();
  }
  batch.advantages.array() -= batch.advantages.mean();
  batch.advantages /= std::sqrt(batch.advantages.squaredNorm() / kSamples);
  return batch;
}

/// A worker's batch of the same samples as a message: raw observations (here the
/// normalised ones), behaviour distributions, rewards, segments of up to 1000 steps.
trpo_ros::TrajectoryBatch hopperMessage(const TrpoBatch& batch) {
  trpo_ros::ExperienceBatch experience;
  trpo_ros::PathBatch& p = experience.paths;
  const Eigen::Index n = batch.observations.cols();
  p.observations = batch.observations;
  p.actions = batch.actions;
  p.distributions = batch.old_distributions;
  p.rewards = batch.advantages;
  for (Eigen::Index end = 1000; end < n + 1000; end += 1000) {
    p.segment_ends.push_back(static_cast<int>(std::min(end, n)));
    p.segment_terminal.push_back(false);
  }
  p.final_observations = batch.observations.leftCols(static_cast<Eigen::Index>(p.segment_ends.size()));
  p.simulator_steps = static_cast<std::uint64_t>(n);
  return trpo_ros::toMsg(experience, "bench", "hopper");
}

/// The update's steps at one batch size; prints its STEP line.
void stepTimings(const StochasticPolicy& policy, const Eigen::VectorXd& theta_old, int samples) {
  const TrpoBatch batch = hopperBatch(policy, theta_old, samples);
  trpo_ros::TrpoWorkspace workspace;
  Eigen::VectorXd gradient, product;
  const Timing grad = median(
      [&] { trpo_ros::surrogateGradient(policy, batch, theta_old, &gradient, &workspace); },
      kStepRepeats);
  TrpoSettings settings;
  FisherSettings fisher;
  fisher.subsample = settings.fvp_subsample;
  fisher.damping = settings.damping;
  FisherVectorProductF fvp_product(policy, theta_old, batch, fisher);
  const Timing fvp = median([&] { fvp_product.apply(gradient, &product); }, kStepRepeats);
  // One line-search try: the policy at a candidate theta, the surrogate and the KL.
  const Eigen::VectorXd candidate = theta_old + 1e-3 * gradient;
  const trpo_ros::Surrogate surrogate(policy.distribution(), batch);
  trpo_ros::PolicyWorkspace policy_workspace;
  Eigen::MatrixXd params;
  Eigen::VectorXd kl;
  double sink = 0.0;
  const Timing line_search = median(
      [&] {
        policy.distributions(candidate, batch.observations, &policy_workspace, &params);
        sink += surrogate.value(params);
        policy.distribution().kl(batch.old_distributions, params, &kl);
        sink += kl.mean();
      },
      kStepRepeats);
  // One trpoUpdate from theta_old with the given settings, in a workspace kept across repeats.
  const auto updateTiming = [&](const TrpoSettings& step, trpo_ros::TrpoWorkspace* workspace) {
    return median(
        [&] {
          Eigen::VectorXd theta = theta_old;
          trpo_ros::trpoUpdate(policy, batch, step, &theta, workspace);
        },
        kStepRepeats);
  };
  trpo_ros::TrpoWorkspace update_workspace;
  const Timing update = updateTiming(settings, &update_workspace);
  // The policy step the learner takes with config/hopper.yaml: every state in the
  // Fisher-vector products and 15 CG iterations (the paper's 10% and 10 above).
  TrpoSettings hopper = settings;
  hopper.fvp_subsample = 1.0;
  hopper.cg_iterations = 15;
  FisherSettings fisher_full = fisher;
  fisher_full.subsample = 1.0;
  FisherVectorProductF fvp_full_product(policy, theta_old, batch, fisher_full);
  const Timing fvp_full = median([&] { fvp_full_product.apply(gradient, &product); }, kStepRepeats);
  const Timing update_hopper = updateTiming(hopper, &update_workspace);
  // The same on 2 threads (config/hopper.yaml's fvp_threads: 2): wall time, both beside.
  TrpoSettings hopper_threads = hopper;
  hopper_threads.fvp_threads = 2;
  trpo_ros::TrpoWorkspace threads_workspace;
  const Timing update_hopper_threads = updateTiming(hopper_threads, &threads_workspace);
  trpo_ros::ValueFunctionSettings value_settings;  // config/hopper.yaml's
  value_settings.epochs = 10;
  value_settings.minibatch_size = 128;
  const Eigen::VectorXd targets = 100.0 * batch.advantages.array().tanh();
  // The fit in float (the default) and in double, on the same batch from the same state.
  const auto fitTiming = [&](bool single_precision, double* loss_after, int threads = 1) {
    trpo_ros::ValueFunctionSettings s = value_settings;
    s.single_precision = single_precision;
    s.threads = threads;
    trpo_ros::ValueFunction value_function(policy.observationSize(), s, 3);
    const trpo_ros::ValueFunctionState initial = value_function.state();
    return median(
        [&] {
          value_function.setState(initial);
          *loss_after = value_function.fit(batch.observations, targets).loss_after;
        },
        kStepRepeats);
  };
  double loss_float = 0.0, loss_double = 0.0;
  const Timing value_fit = fitTiming(true, &loss_float);
  const Timing value_fit_double = fitTiming(false, &loss_double);
  double loss_threads = 0.0;
  const Timing value_fit_threads = fitTiming(true, &loss_threads, 2);
  const trpo_ros::TrajectoryBatch message = hopperMessage(batch);
  const Timing convert = median(
      [&] {
        const trpo_ros::ExperienceBatch converted = trpo_ros::fromMsg(message);
        sink += converted.paths.rewards(0);
      },
      kStepRepeats);
  std::printf(
      "STEP update samples=%d grad_ms=%.2f fvp_ms=%.2f fvp_full_ms=%.2f line_search_try_ms=%.2f "
      "update_ms=%.2f update_hopper_ms=%.2f update_hopper_wall_ms=%.2f "
      "update_hopper_2threads_wall_ms=%.2f value_fit_ms=%.2f value_fit_double_ms=%.2f "
      "fit_loss=%.4f fit_loss_double=%.4f value_fit_wall_ms=%.2f value_fit_2threads_wall_ms=%.2f "
      "fit_loss_2threads=%.4f convert_ms=%.2f%s\n",
      samples, grad.cpu_ms, fvp.cpu_ms, fvp_full.cpu_ms, line_search.cpu_ms, update.cpu_ms,
      update_hopper.cpu_ms, update_hopper.wall_ms, update_hopper_threads.wall_ms,
      value_fit.cpu_ms, value_fit_double.cpu_ms, loss_float, loss_double, value_fit.wall_ms,
      value_fit_threads.wall_ms, loss_threads, convert.cpu_ms,
      sink == 12345.678 ? " " : "");
  std::fflush(stdout);
}

/// The learner's steps around the update at one batch size, with config/hopper.yaml's
/// trainer settings; prints its STEP learner line. Wall-clock ms, median of 3: the
/// Trainer's update in its three parts (advantages: normaliser merge, normalisation,
/// values, GAE and the forward pass at theta_old; the policy step; the value fit), and
/// what the learner does per iteration besides: the normaliser merge alone, screening a
/// batch, copying the trainer (the learner updates a copy), the checkpoint's bytes and
/// their atomic write (fsync).
void learnerTimings(const StochasticPolicy& policy, const Eigen::VectorXd& theta_old,
                    int samples) {
  const TrpoBatch batch = hopperBatch(policy, theta_old, samples);
  const trpo_ros::TrajectoryBatch message = hopperMessage(batch);
  trpo_ros::ExperienceBatch experience = trpo_ros::fromMsg(message);
  trpo_ros::TrainerSettings settings;  // config/hopper.yaml's
  settings.gamma = 0.995;
  settings.trpo.cg_iterations = 15;
  settings.trpo.fvp_subsample = 1.0;
  settings.trpo.fvp_threads = 2;
  settings.value_function.epochs = 10;
  settings.value_function.minibatch_size = 128;
  trpo_ros::Trainer trainer(policy.architecture(), settings, 0);
  std::vector<double> advantage, policy_step, value, whole;
  for (int i = 0; i < kStepRepeats + 1; ++i) {  // the first is a warm-up
    experience.policy_version = trainer.policyVersion();
    const auto start = std::chrono::steady_clock::now();
    const trpo_ros::IterationResult r = trainer.update({experience});
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (i == 0) continue;
    advantage.push_back(1e3 * r.advantage_seconds);
    policy_step.push_back(1e3 * r.policy_seconds);
    value.push_back(1e3 * r.value_seconds);
    whole.push_back(ms);
  }
  const auto mid = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  trpo_ros::ObservationNormalizer normalizer = policy.normalizer();
  const Timing normalizer_merge = median([&] {
    normalizer = policy.normalizer();
    normalizer.update(experience.paths.observations);
  }, kStepRepeats);
  trpo_ros::ExperienceBounds bounds;
  bounds.observation = Eigen::VectorXd::Constant(policy.observationSize(), 1e9);
  experience.policy_version = 0;
  const Timing screen = median([&] { trpo_ros::screenExperience(experience, policy, bounds); },
                               kStepRepeats);
  double sink = 0.0;
  const Timing copy = median([&] {
    const trpo_ros::Trainer next(trainer);
    sink += static_cast<double>(next.iteration());
  }, kStepRepeats);
  std::vector<std::uint8_t> bytes;
  const Timing checkpoint_bytes = median([&] { bytes = trainer.checkpointBytes(); }, kStepRepeats);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("bench_update_" + std::to_string(::getpid()) + ".ckpt")).string();
  const Timing checkpoint_write = median([&] { trainer.saveCheckpoint(path); }, kStepRepeats);
  std::filesystem::remove(path);
  std::printf(
      "STEP learner samples=%d update_wall_ms=%.2f advantage_ms=%.2f policy_ms=%.2f "
      "value_fit_ms=%.2f normalizer_merge_ms=%.2f screen_ms=%.2f trainer_copy_ms=%.2f "
      "checkpoint_bytes_ms=%.2f checkpoint_write_ms=%.2f checkpoint_kib=%zu%s\n",
      samples, mid(whole), mid(advantage), mid(policy_step), mid(value), normalizer_merge.wall_ms,
      screen.wall_ms, copy.wall_ms, checkpoint_bytes.wall_ms, checkpoint_write.wall_ms,
      bytes.size() / 1024, sink == 12345.678 ? " " : "");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  Eigen::setNbThreads(1);
  namespace tools = trpo_ros::tools;
  const std::string usage = "usage: ./trpo bench update [--sizes N1,N2,...] (\"\" for none)\n";
  std::vector<int> sizes = {2048, 25000, 100000};
  std::string sizes_text;
  tools::po::options_description options("options");
  options.add_options()("sizes", tools::po::value(&sizes_text),
                        "batch sizes of the step timings, default 2048,25000,100000");
  tools::parseOrExit("bench update", usage, [&] {
    if (tools::parseCommandLine(argc, argv, options, usage).count("sizes")) {
      sizes = tools::parseIntList("--sizes", sizes_text, 1);
    }
  });
  PolicyArchitecture architecture;
  architecture.distribution = "gaussian";
  architecture.observation_size = 11;
  architecture.action_size = 3;
  architecture.hidden_sizes = {64, 64};
  StochasticPolicy policy(architecture, 7);
  // A policy some way into training: the output layer is no longer at its 0.01 init.
  std::mt19937_64 engine(2);
  std::normal_distribution<double> normal(0.0, 0.05);
  Eigen::VectorXd theta_old = policy.theta();
  for (Eigen::Index i = 0; i < theta_old.size(); ++i) theta_old(i) += normal(engine);
  policy.setTheta(theta_old);
  std::printf("the update's steps, CPU ms (median of %d), value fit 64-64 x 10 epochs x 128:\n",
              kStepRepeats);
  for (int samples : sizes) {
    if (samples > 0) stepTimings(policy, theta_old, samples);
  }
  std::printf("the learner's steps around it (config/hopper.yaml's trainer), wall ms (median of %d):\n",
              kStepRepeats);
  for (int samples : sizes) {
    if (samples > 0) learnerTimings(policy, theta_old, samples);
  }
  const TrpoBatch batch = hopperBatch(policy, theta_old);

  // Both sides keep their buffers between repeats, as a training loop does, so neither
  // pays for first-touching fresh memory (costly on virtual machines).
  trpo_ros::TrpoWorkspace gradient_workspace, update_workspace;
  Eigen::VectorXd gradient;
  const Timing grad = median([&] {
    trpo_ros::surrogateGradient(policy, batch, theta_old, &gradient, &gradient_workspace);
  });

  TrpoSettings settings;  // paper defaults: delta 0.01, 10 CG iterations, 10% FVP
  FisherSettings fisher;
  fisher.subsample = settings.fvp_subsample;
  fisher.damping = settings.damping;
  FisherVectorProductF fvp_product(policy, theta_old, batch, fisher);  // the default precision
  Eigen::VectorXd product;
  const Timing fvp = median([&] { fvp_product.apply(gradient, &product); });

  TrpoStats stats;
  const auto update = [&](const TrpoSettings& s) {
    return median([&] {
      Eigen::VectorXd theta = theta_old;
      stats = trpo_ros::trpoUpdate(policy, batch, s, &theta, &update_workspace);
    });
  };
  const Timing update_sub = update(settings);
  const TrpoStats stats_sub = stats;
  TrpoSettings full = settings;
  full.fvp_subsample = 1.0;
  const Timing update_full = update(full);
  const TrpoStats stats_full = stats;
  // The same two updates with the Fisher-vector products in double, for comparison.
  TrpoSettings exact = settings;
  exact.fvp_single_precision = false;
  const Timing update_double = update(exact);
  exact.fvp_subsample = 1.0;
  const Timing update_full_double = update(exact);

  std::printf("policy: 11-64-64-3 tanh Gaussian, %d parameters; batch %d samples; median of %d\n",
              policy.numParameters(), kSamples, kRepeats);
  for (const auto& [name, s] :
       {std::make_pair("10%", stats_sub), std::make_pair("full", stats_full)}) {
    std::printf(
        "update (FVP on %s, %d states): accepted=%d cg_iterations=%d line_search_steps=%d "
        "kl=%.5f surrogate %+.5f -> %+.5f\n",
        name, s.fvp_states, s.accepted, s.cg_iterations, s.line_search_steps, s.mean_kl,
        s.surrogate_before, s.surrogate_after);
  }
  std::printf("FVP in double instead of float (cpu ms): update_ms=%.2f update_full_ms=%.2f\n",
              update_double.cpu_ms, update_full_double.cpu_ms);
  std::printf(
      "wall-clock ms: grad=%.2f fvp=%.2f update=%.2f update_full=%.2f update_double=%.2f "
      "update_full_double=%.2f\n",
      grad.wall_ms, fvp.wall_ms, update_sub.wall_ms, update_full.wall_ms, update_double.wall_ms,
      update_full_double.wall_ms);
  std::printf(
      "BENCH update samples=%d params=%d grad_ms=%.2f fvp_ms=%.2f update_ms=%.2f "
      "update_full_ms=%.2f update_over_grad=%.2f\n",
      kSamples, policy.numParameters(), grad.cpu_ms, fvp.cpu_ms, update_sub.cpu_ms,
      update_full.cpu_ms, update_sub.cpu_ms / grad.cpu_ms);
  return 0;
}
