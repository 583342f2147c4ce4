/// @file update.cpp
/// `./trpo bench update`: cost of one TRPO update against one plain gradient of the
/// surrogate, side by side on the same batch (paper section 6: "only slightly more
/// expensive than computing the gradient itself"). Hopper-shaped: 25,000 samples,
/// 11 observations, 3 actions, 64-64 tanh Gaussian policy, 10 CG iterations; the
/// Fisher-vector product on 10% of the states and on all of them, in float (the
/// default), and in double for comparison. Single thread; medians over repeats of the
/// thread's CPU time (what one core spends: stable on a shared machine, where wall time
/// also counts waiting for the CPU); the wall-clock medians are printed beside them.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/core/fisher.h"
#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/trpo.h"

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

struct Timing {
  double cpu_ms = 0.0;   ///< median CPU time of this thread
  double wall_ms = 0.0;  ///< median wall-clock time
};

double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

Timing median(const std::function<void()>& run) {
  std::vector<double> cpu, wall;
  run();  // warm-up: first-touch of buffers and caches
  for (int i = 0; i < kRepeats; ++i) {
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
  return Timing{cpu[kRepeats / 2], wall[kRepeats / 2]};
}

/// States from N(0, 1) (what the normaliser outputs), actions sampled from the policy,
/// advantages rewarding actions near a smooth function of the state, standardised.
TrpoBatch hopperBatch(const StochasticPolicy& policy, const Eigen::VectorXd& theta) {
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

}  // namespace

int main() {
  Eigen::setNbThreads(1);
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
