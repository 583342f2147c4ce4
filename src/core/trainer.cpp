#include "trpo_ros/core/trainer.h"

#include <array>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "trpo_ros/core/atomic_file.h"
#include "trpo_ros/core/binary_io.h"
#include "trpo_ros/core/block_threads.h"
#include "trpo_ros/core/column_blocks.h"
#include "trpo_ros/core/estimators.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/core/setting_problem.h"
#include "trpo_ros/core/splitmix64.h"

namespace trpo_ros {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Independent seeds per purpose from one trainer seed.
std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  return splitmix64(splitmix64(seed ^ splitmix64(stream)) ^ index);
}
constexpr std::uint64_t kValueFunctionStream = 1;
constexpr std::uint64_t kFisherStream = 2;

constexpr std::array<std::uint8_t, 8> kCheckpointMagic = {'T', 'R', 'P', 'O', 'C', 'K', 'P', 'T'};
// Version 1: without reward statistics (written when rewards are not normalised, so those
// checkpoints stay as they were); version 2 appends them.
constexpr std::uint32_t kCheckpointVersion = 1;
constexpr std::uint32_t kCheckpointVersionRewards = 2;
// Workers with a running return in a checkpoint (a bound for reading).
constexpr std::uint32_t kMaxCheckpointWorkers = 1u << 16;
// Policy theta plus value-function theta and two Adam moments, 8 bytes each, and a
// margin for everything else.
constexpr std::size_t kMaxCheckpointBytes =
    4 * PolicyFileLimits::kMaxParameters * 8 + (64u << 20);

[[noreturn]] void batchError(std::size_t index, const std::string& problem) {
  throw std::invalid_argument("Trainer::update: batch " + std::to_string(index) + ": " + problem);
}

void checkShape(std::size_t index, const char* what, const Eigen::MatrixXd& m, Eigen::Index rows,
                Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) {
    batchError(index, std::string(what) + " is " + std::to_string(m.rows()) + " x " +
                          std::to_string(m.cols()) + ", expected " + std::to_string(rows) + " x " +
                          std::to_string(cols));
  }
  if (!m.allFinite()) batchError(index, std::string(what) + " has a non-finite entry");
}

void writeArchitecture(const PolicyArchitecture& a, BinaryWriter* w) {
  w->string(a.distribution);
  w->u32(static_cast<std::uint32_t>(a.observation_size));
  w->u32(static_cast<std::uint32_t>(a.action_size));
  w->u32(static_cast<std::uint32_t>(a.hidden_sizes.size()));
  for (int h : a.hidden_sizes) w->u32(static_cast<std::uint32_t>(h));
  w->f64(a.initial_log_std);
  w->f64(a.output_scale);
  w->f64(a.observation_clip);
}

std::vector<int> readSizes(BinaryReader* r, const char* what) {
  const std::uint32_t count = r->u32(what);
  if (count > PolicyFileLimits::kMaxHiddenLayers) {
    r->fail(std::string(what) + ": " + std::to_string(count) + " layers, at most " +
            std::to_string(PolicyFileLimits::kMaxHiddenLayers));
  }
  std::vector<int> sizes;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint32_t h = r->u32(what);
    if (h < 1 || h > PolicyFileLimits::kMaxDimension) {
      r->fail(std::string(what) + ": layer size " + std::to_string(h) + " out of range");
    }
    sizes.push_back(static_cast<int>(h));
  }
  return sizes;
}

std::string describe(const PolicyArchitecture& a) {
  std::string hidden;
  for (int h : a.hidden_sizes) hidden += (hidden.empty() ? "" : ",") + std::to_string(h);
  return a.distribution + " " + std::to_string(a.observation_size) + " -> [" + hidden + "] -> " +
         std::to_string(a.action_size);
}

bool sameArchitecture(const PolicyArchitecture& a, const PolicyArchitecture& b) {
  return a.distribution == b.distribution && a.observation_size == b.observation_size &&
         a.action_size == b.action_size && a.hidden_sizes == b.hidden_sizes &&
         a.initial_log_std == b.initial_log_std && a.output_scale == b.output_scale &&
         a.observation_clip == b.observation_clip;
}

/// True when every state's K branch actions are the K actions 0..K-1 of a categorical
/// policy, each once: the case of the paper's eq. 15.
bool enumeratesAllActions(const Eigen::MatrixXd& actions, int k) {
  std::vector<bool> seen(static_cast<std::size_t>(k));
  for (Eigen::Index s = 0; s * k < actions.cols(); ++s) {
    std::fill(seen.begin(), seen.end(), false);
    for (int j = 0; j < k; ++j) {
      const double a = actions(0, s * k + j);
      const int index = static_cast<int>(a);
      if (a != index || index < 0 || index >= k || seen[index]) return false;
      seen[index] = true;
    }
  }
  return true;
}

// Refuses bad settings before any member is built from them (the message names the key).
const TrainerSettings& checked(const TrainerSettings& settings) {
  const std::string problem = trainerSettingsProblem(settings);
  if (!problem.empty()) throw std::invalid_argument("TrainerSettings: " + problem);
  return settings;
}

WeightInit weightInit(const TrainerSettings& settings) {
  return settings.orthogonal_init ? WeightInit::kOrthogonal : WeightInit::kNormc;
}

}  // namespace

Trainer::Trainer(const PolicyArchitecture& architecture, const TrainerSettings& settings,
                 std::uint64_t seed)
    : architecture_(architecture),
      settings_(checked(settings)),
      seed_(seed),
      policy_(architecture, seed, weightInit(settings)),
      value_function_(architecture.observation_size, settings.value_function,
                      deriveSeed(seed, kValueFunctionStream, 0), weightInit(settings)),
      reward_normalizer_(settings.reward_normalization),
      spare_value_function_(value_function_) {}

std::string trainerSettingsProblem(const TrainerSettings& settings) {
  const auto in_unit_interval = [](const std::string& name, double value) -> std::string {
    return value >= 0.0 && value <= 1.0 ? "" : settingProblem(name + " must be in [0, 1]", value);
  };
  std::string problem = in_unit_interval("gamma", settings.gamma);
  if (problem.empty()) problem = in_unit_interval("gae_lambda", settings.gae_lambda);
  if (problem.empty()) {
    problem = trpoSettingsProblem(settings.trpo);
    if (!problem.empty()) problem = "trpo/" + problem;
  }
  if (problem.empty()) {
    problem = valueFunctionSettingsProblem(settings.value_function);
    if (!problem.empty()) problem = "value_function/" + problem;
  }
  if (problem.empty()) problem = rewardNormalizerSettingsProblem(settings.reward_normalization);
  return problem;
}

void Trainer::checkBatches(const std::vector<ExperienceBatch>& batches, bool* vine) const {
  if (batches.empty()) throw std::invalid_argument("Trainer::update: no batches");
  const int o = policy_.observationSize();
  const int a = policy_.actionSize();
  const int d = policy_.distributionSize();
  int steps = 0;
  *vine = batches[0].vine.numStates() > 0;
  for (std::size_t i = 0; i < batches.size(); ++i) {
    const ExperienceBatch& b = batches[i];
    if (b.policy_version != policy_version_) {
      batchError(i, "sampled by policy version " + std::to_string(b.policy_version) +
                        ", the current version is " + std::to_string(policy_version_));
    }
    const PathBatch& p = b.paths;
    try {
      checkSegments(p);
    } catch (const std::invalid_argument& e) {
      batchError(i, e.what());
    }
    const int n = p.numSteps();
    steps += n;
    checkShape(i, "paths.observations", p.observations, n > 0 ? o : p.observations.rows(), n);
    checkShape(i, "paths.actions", p.actions, n > 0 ? a : p.actions.rows(), n);
    checkShape(i, "paths.distributions", p.distributions, n > 0 ? d : p.distributions.rows(), n);
    checkShape(i, "paths.final_observations", p.final_observations,
               p.final_observations.cols() > 0 ? o : p.final_observations.rows(),
               p.final_observations.cols());
    if (!p.rewards.allFinite()) batchError(i, "paths.rewards has a non-finite entry");
    for (double r : p.episode_returns) {
      if (!std::isfinite(r)) batchError(i, "an episode return is not finite");
    }
    const VineBatch& v = b.vine;
    if ((v.numStates() > 0) != *vine) {
      batchError(i, "mixes vine and single-path batches in one update");
    }
    if (*vine && settings_.reward_normalization.enabled) {
      batchError(i, "is vine; reward_normalization is for single path only");
    }
    if (*vine) {
      const int s = v.numStates();
      const int k = v.actions_per_state;
      if (k != batches[0].vine.actions_per_state || k < 1) {
        batchError(i, "vine actions_per_state is " + std::to_string(k) + ", batch 0 has " +
                          std::to_string(batches[0].vine.actions_per_state) + " (must be >= 1)");
      }
      checkShape(i, "vine.observations", v.observations, o, s);
      checkShape(i, "vine.actions", v.actions, a, static_cast<Eigen::Index>(s) * k);
      checkShape(i, "vine.distributions", v.distributions, d, s);
      if (v.q.size() != static_cast<Eigen::Index>(s) * k || !v.q.allFinite()) {
        batchError(i, "vine.q needs " + std::to_string(s * k) + " finite entries, has " +
                          std::to_string(v.q.size()));
      }
    }
  }
  if (!*vine && steps == 0) throw std::invalid_argument("Trainer::update: the batches hold no steps");
}

void Trainer::checkStateFinite() const {
  const auto check = [](const Eigen::VectorXd& values, const char* what) {
    for (Eigen::Index i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values(i))) {
        throw std::invalid_argument(std::string("Trainer::update: the batches make the ") + what +
                                    " non-finite (entry " + std::to_string(i) + " is " +
                                    std::to_string(values(i)) +
                                    "): values far beyond the task's range?");
      }
    }
  };
  const ObservationNormalizer& normalizer = policy_.normalizer();
  check(normalizer.mean(), "observation normaliser's mean");
  check(normalizer.stddev(), "observation normaliser's std");
  check(normalizer.m2(), "observation normaliser's moments");
  check(policy_.theta(), "policy parameters");
  const ValueFunctionState& v = value_function_.state();
  check(v.theta, "value function's parameters");
  check(v.adam_m, "value function's optimiser state");
  check(v.adam_v, "value function's optimiser state");
  if (!std::isfinite(v.target_mean) || !std::isfinite(v.target_std)) {
    throw std::invalid_argument(
        "Trainer::update: the batches make the value function's target scale non-finite");
  }
}

void Trainer::mergeObservationStatistics(const std::vector<ExperienceBatch>& batches) {
  // Trunk paths only: vine states are drawn from them and would count twice. An empty
  // batch may have any number of rows (checkBatches), so it is skipped, not merged.
  for (const ExperienceBatch& b : batches) {
    if (b.paths.numSteps() > 0) policy_.normalizer().update(b.paths.observations);
  }
  checkStateFinite();
}

IterationResult Trainer::update(const std::vector<ExperienceBatch>& batches) {
  const std::uint32_t policy_version = policy_version_;
  const std::uint64_t iteration = iteration_, env_steps = env_steps_;
  const Eigen::VectorXd theta = policy_.theta();
  const ObservationNormalizer normalizer = policy_.normalizer();
  const RewardNormalizer reward_normalizer = reward_normalizer_;
  IterationResult result = updatePolicy(batches);
  try {
    fitValueFunction(&result);
  } catch (...) {
    // All or nothing, as before the split: the policy step is undone too.
    policy_.normalizer() = normalizer;
    reward_normalizer_ = reward_normalizer;
    policy_.setTheta(theta);
    policy_version_ = policy_version;
    iteration_ = iteration;
    env_steps_ = env_steps;
    throw;
  }
  return result;
}

IterationResult Trainer::updatePolicy(const std::vector<ExperienceBatch>& batches) {
  const Clock::time_point start = Clock::now();
  if (value_fit_pending_) {
    throw std::invalid_argument(
        "Trainer::updatePolicy: the value fit of iteration " + std::to_string(iteration_) +
        " is pending (call fitValueFunction first)");
  }
  bool vine = false;
  checkBatches(batches, &vine);
  // The checks above catch bad data; should anything later still throw (say, settings
  // trpoUpdate rejects), the trainer is put back as it was.
  const ObservationNormalizer normalizer = policy_.normalizer();
  const RewardNormalizer reward_normalizer = reward_normalizer_;
  const Eigen::VectorXd theta = policy_.theta();
  try {
    return step(batches, vine, start);
  } catch (...) {
    policy_.normalizer() = normalizer;
    reward_normalizer_ = reward_normalizer;
    policy_.setTheta(theta);
    value_fit_pending_ = false;
    throw;
  }
}

void Trainer::fitValueFunction(IterationResult* result) {
  if (!value_fit_pending_) {
    throw std::invalid_argument("Trainer::fitValueFunction: no value fit is pending");
  }
  value_fit_pending_ = false;
  const Clock::time_point value_start = Clock::now();
  if (pending_vine_) {
    result->value_loss_before = result->value_loss = std::numeric_limits<double>::quiet_NaN();
  } else {
    // On a copy (buffers kept between iterations), swapped in on success.
    spare_value_function_.setState(value_function_.state());
    const ValueFitStats fit = spare_value_function_.fit(pending_observations_, pending_targets_);
    std::swap(value_function_, spare_value_function_);
    try {
      checkStateFinite();  // a fit gone non-finite is not kept
    } catch (...) {
      std::swap(value_function_, spare_value_function_);
      throw;
    }
    result->value_loss_before = fit.loss_before;
    result->value_loss = fit.loss_after;
  }
  result->value_seconds = secondsSince(value_start);
  // The update's own time: the policy part and the fit, not the gap between them.
  result->update_seconds = pending_policy_part_seconds_ + result->value_seconds;
}

IterationResult Trainer::step(const std::vector<ExperienceBatch>& batches, bool vine,
                              std::chrono::steady_clock::time_point start) {
  IterationResult result;
  for (const ExperienceBatch& b : batches) {
    result.batch_env_steps += b.paths.simulator_steps;
    result.episodes += static_cast<int>(b.paths.episode_returns.size());
    for (double r : b.paths.episode_returns) result.mean_return += r;
  }
  result.mean_return = result.episodes > 0 ? result.mean_return / result.episodes
                                           : std::numeric_limits<double>::quiet_NaN();

  // The batch enters the statistics before the normalised copies are made, or, with
  // normalize_as_sampled, just after them (the step and the fit then see the behaviour
  // policy's normalisation).
  const bool merge_after_copies =
      settings_.normalize_observations && settings_.normalize_as_sampled;
  if (settings_.normalize_observations && !merge_after_copies) {
    mergeObservationStatistics(batches);
  }
  const ObservationNormalizer& normalizer = policy_.normalizer();
  const bool scale_rewards = !vine && settings_.reward_normalization.enabled;
  if (scale_rewards) reward_normalizer_.normalize(batches, &scaled_rewards_);

  // The surrogate batch: every batch's states, normalised, in batch order.
  TrpoBatch batch;
  Eigen::MatrixXd behaviour;  // the stored distributions of the behaviour policy
  Eigen::VectorXd value_targets;
  int states = 0, samples = 0;
  for (const ExperienceBatch& b : batches) {
    states += vine ? b.vine.numStates() : b.paths.numSteps();
    samples += vine ? static_cast<int>(b.vine.q.size()) : b.paths.numSteps();
  }
  const int k = vine ? batches[0].vine.actions_per_state : 1;
  batch.actions_per_state = k;
  batch.observations.resize(policy_.observationSize(), states);
  batch.actions.resize(policy_.actionSize(), samples);
  batch.advantages.resize(samples);
  behaviour.resize(policy_.distributionSize(), states);
  if (!vine) value_targets.resize(samples);

  // First the batches' states, normalised, side by side; then two independent parts,
  // on two threads when the update has them (trpo/fvp_threads > 1) and the batch is
  // large enough (column_blocks.h): the values and GAE, and the policy's forward pass
  // at theta_old. Each computes what it did alone, so the
  // results are the same bits either way.
  Eigen::MatrixXd normalized;
  std::vector<Eigen::MatrixXd> normalized_final(batches.size());
  int state_offset = 0, sample_offset = 0;
  for (std::size_t i = 0; i < batches.size(); ++i) {
    const ExperienceBatch& b = batches[i];
    if (vine) {
      const VineBatch& v = b.vine;
      const int s = v.numStates();
      normalizer.normalizeBatch(v.observations, &normalized);
      batch.observations.middleCols(state_offset, s) = normalized;
      behaviour.middleCols(state_offset, s) = v.distributions;
      batch.actions.middleCols(sample_offset, s * k) = v.actions;
      batch.advantages.segment(sample_offset, s * k) = v.q;
      state_offset += s;
      sample_offset += s * k;
      continue;
    }
    const PathBatch& p = b.paths;
    const int n = p.numSteps();
    if (n == 0) continue;
    normalizer.normalizeBatch(p.observations, &normalized);
    normalizer.normalizeBatch(p.final_observations, &normalized_final[i]);
    batch.observations.middleCols(state_offset, n) = normalized;
    behaviour.middleCols(state_offset, n) = p.distributions;
    batch.actions.middleCols(sample_offset, n) = p.actions;
    state_offset += n;
    sample_offset += n;
  }
  if (merge_after_copies) mergeObservationStatistics(batches);
  const auto valuesAndAdvantages = [&] {
    Eigen::VectorXd values, final_values, advantages, targets;
    PathBatch scaled;  // a batch with its rewards normalised, when they are
    int offset = 0;
    for (std::size_t i = 0; i < batches.size(); ++i) {
      if (scale_rewards) {
        scaled = batches[i].paths;
        scaled.rewards = scaled_rewards_[i];
      }
      const PathBatch& p = scale_rewards ? scaled : batches[i].paths;
      const int n = p.numSteps();
      if (n == 0) continue;
      value_function_.predict(batch.observations.middleCols(offset, n), &values);
      value_function_.predict(normalized_final[i], &final_values);
      generalizedAdvantages(p, settings_.gamma, settings_.gae_lambda, values, final_values,
                            &advantages, &targets);
      batch.advantages.segment(offset, n) = advantages;
      value_targets.segment(offset, n) = targets;
      offset += n;
    }
  };
  // Into the kept workspace: a fresh one is megabytes of pages to fault in per update.
  const auto forwardAtThetaOld = [&] {
    policy_.distributions(policy_.theta(), batch.observations, &buffers_.trpo.batch,
                          &batch.old_distributions);
  };
  BlockThreads* threads = nullptr;
  if (!vine && states >= 2 * kMinBatchColumnsPerThread) {
    threads = buffers_.trpo.threadsFor(settings_.trpo.fvp_threads);
  }
  if (vine) {
    forwardAtThetaOld();
  } else if (threads != nullptr) {
    threads->run([&](int part) {
      if (part == 0) valuesAndAdvantages();
      if (part == 1) forwardAtThetaOld();
    });
  } else {
    valuesAndAdvantages();
    forwardAtThetaOld();
  }
  if (!value_targets.allFinite()) {
    throw std::invalid_argument(
        "Trainer::update: the batches make the value targets non-finite (rewards or "
        "observations far beyond the task's range?)");
  }
  if (vine) {
    const bool enumerate_actions = policy_.isDiscrete() &&
                                   k == policy_.architecture().action_size &&
                                   enumeratesAllActions(batch.actions, k);
    batch.surrogate =
        enumerate_actions ? SurrogateKind::kVineAllActions : SurrogateKind::kVineSelfNormalized;
  } else {
    batch.surrogate = SurrogateKind::kSinglePath;
    if (settings_.standardize_advantages) standardize(&batch.advantages);
  }
  if (!batch.advantages.allFinite()) {
    throw std::invalid_argument(
        "Trainer::update: the batches make the advantages non-finite (rewards, Q-values or "
        "observations far beyond the task's range?)");
  }
  buffers_.trpo.batch_holds_theta_old = true;  // trpoUpdate's first forward pass
  Eigen::VectorXd behaviour_kl;
  policy_.distribution().kl(behaviour, batch.old_distributions, &behaviour_kl);
  result.behaviour_kl = behaviour_kl.mean();
  result.samples = samples;
  result.advantage_seconds = secondsSince(start);

  const Clock::time_point policy_start = Clock::now();
  TrpoSettings trpo = settings_.trpo;
  trpo.fvp_seed = deriveSeed(seed_, kFisherStream, iteration_);
  Eigen::VectorXd theta = policy_.theta();
  result.trpo = trpoUpdate(policy_, batch, trpo, &theta, &buffers_.trpo);
  if (!std::isfinite(result.trpo.surrogate_before)) {
    throw std::invalid_argument(
        "Trainer::update: the surrogate of the batches is not finite at the current policy "
        "(actions far outside the behaviour distributions?)");
  }
  if (result.trpo.accepted) policy_.setTheta(theta);
  result.policy_seconds = secondsSince(policy_start);

  pending_vine_ = vine;
  if (!vine) {
    pending_observations_.swap(batch.observations);
    pending_targets_.swap(value_targets);
  }
  checkStateFinite();
  value_fit_pending_ = true;

  ++iteration_;
  ++policy_version_;
  env_steps_ += result.batch_env_steps;
  result.iteration = iteration_;
  result.policy_version = policy_version_;
  result.env_steps = env_steps_;
  pending_policy_part_seconds_ = secondsSince(start);
  result.update_seconds = pending_policy_part_seconds_;
  return result;
}

void Trainer::saveCheckpoint(const std::string& path) const {
  const std::vector<std::uint8_t> bytes = checkpointBytes();
  try {
    writeFileAtomically(path, bytes);
  } catch (const FileError& e) {
    throw CheckpointError(e.what());
  }
}

std::vector<std::uint8_t> Trainer::checkpointBytes() const {
  if (value_fit_pending_) {
    throw std::invalid_argument("Trainer::checkpointBytes: the value fit of iteration " +
                                std::to_string(iteration_) + " is still pending");
  }
  BinaryWriter w;
  const bool rewards = settings_.reward_normalization.enabled;
  w.raw(kCheckpointMagic.data(), kCheckpointMagic.size());
  w.u32(rewards ? kCheckpointVersionRewards : kCheckpointVersion);
  writeArchitecture(architecture_, &w);
  w.u64(seed_);
  w.u32(policy_version_);
  w.u64(iteration_);
  w.u64(env_steps_);
  w.f64Array(policy_.theta());
  // The normaliser's exact moments, not its NormalizerState: resuming continues the
  // running statistics bit for bit.
  const ObservationNormalizer& normalizer = policy_.normalizer();
  w.f64(normalizer.count());
  w.f64Array(normalizer.mean());
  w.f64Array(normalizer.m2());
  const ValueFunctionState& v = value_function_.state();
  w.u32(static_cast<std::uint32_t>(settings_.value_function.hidden_sizes.size()));
  for (int h : settings_.value_function.hidden_sizes) w.u32(static_cast<std::uint32_t>(h));
  w.f64Array(v.theta);
  w.f64Array(v.adam_m);
  w.f64Array(v.adam_v);
  w.u64(v.adam_steps);
  w.f64(v.target_mean);
  w.f64(v.target_std);
  w.u64(v.fits);
  w.u64(v.seed);
  if (rewards) {
    const RunningMeanStd& statistics = reward_normalizer_.statistics();
    w.f64(statistics.mean);
    w.f64(statistics.var);
    w.f64(statistics.count);
    w.u32(static_cast<std::uint32_t>(reward_normalizer_.returns().size()));
    for (const auto& entry : reward_normalizer_.returns()) {
      w.string(entry.first);
      w.f64(entry.second);
    }
  }
  w.crc();
  return w.bytes();
}

void Trainer::loadCheckpoint(const std::string& path) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = readFileBytes(path, kMaxCheckpointBytes);
  } catch (const FileError& e) {
    throw CheckpointError(e.what());
  }
  loadCheckpointBytes(bytes, path);
}

void Trainer::loadCheckpointBytes(const std::vector<std::uint8_t>& bytes,
                                  const std::string& context) {
  try {
    restoreCheckpoint(bytes, context);
  } catch (const BinaryFormatError& e) {
    throw CheckpointError(e.what());
  }
}

void Trainer::restoreCheckpoint(const std::vector<std::uint8_t>& bytes,
                                const std::string& context) {
  BinaryReader r(bytes, context);
  std::array<std::uint8_t, 8> magic{};
  r.raw("magic", magic.data(), magic.size());
  if (magic != kCheckpointMagic) r.fail("not a trpo_ros trainer checkpoint (wrong magic bytes)");
  const std::uint32_t version = r.u32("format version");
  if (version != kCheckpointVersion && version != kCheckpointVersionRewards) {
    r.fail("unsupported checkpoint version " + std::to_string(version) + " (this build reads " +
           std::to_string(kCheckpointVersion) + " and " +
           std::to_string(kCheckpointVersionRewards) + ")");
  }
  const bool rewards = version == kCheckpointVersionRewards;
  if (rewards != settings_.reward_normalization.enabled) {
    r.fail(rewards ? "the checkpoint was trained with reward_normalization/enabled true, this "
                     "trainer has it false"
                   : "the checkpoint was trained without reward normalisation, this trainer "
                     "has reward_normalization/enabled true");
  }
  PolicyArchitecture a;
  a.distribution = r.string("distribution name", PolicyFileLimits::kMaxString);
  a.observation_size = static_cast<int>(r.u32("observation size"));
  a.action_size = static_cast<int>(r.u32("action size"));
  a.hidden_sizes = readSizes(&r, "policy hidden sizes");
  a.initial_log_std = r.f64("initial log-std");
  a.output_scale = r.f64("output scale");
  a.observation_clip = r.f64("observation clip");
  if (!sameArchitecture(a, architecture_)) {
    r.fail("the checkpoint's policy is " + describe(a) + ", this trainer's is " +
           describe(architecture_));
  }
  const std::uint64_t seed = r.u64("seed");
  const std::uint32_t policy_version = r.u32("policy version");
  const std::uint64_t iteration = r.u64("iteration");
  const std::uint64_t env_steps = r.u64("environment steps");
  const Eigen::VectorXd theta = r.f64Array("policy theta", PolicyFileLimits::kMaxParameters);
  const double count = r.f64("observation count");
  const Eigen::VectorXd mean = r.f64Array("observation mean", PolicyFileLimits::kMaxDimension);
  const Eigen::VectorXd m2 = r.f64Array("observation m2", PolicyFileLimits::kMaxDimension);
  if (readSizes(&r, "value-function hidden sizes") != settings_.value_function.hidden_sizes) {
    r.fail("the checkpoint's value function has other hidden sizes than this trainer's");
  }
  ValueFunctionState v;
  v.theta = r.f64Array("value theta", PolicyFileLimits::kMaxParameters);
  v.adam_m = r.f64Array("value Adam m", PolicyFileLimits::kMaxParameters);
  v.adam_v = r.f64Array("value Adam v", PolicyFileLimits::kMaxParameters);
  v.adam_steps = r.u64("value Adam steps");
  v.target_mean = r.f64("value target mean");
  v.target_std = r.f64("value target std");
  v.fits = r.u64("value fits");
  v.seed = r.u64("value seed");
  RunningMeanStd reward_statistics;
  std::map<std::string, double> running_returns;
  if (rewards) {
    reward_statistics.mean = r.f64("reward statistics mean");
    reward_statistics.var = r.f64("reward statistics var");
    reward_statistics.count = r.f64("reward statistics count");
    const std::uint32_t workers = r.u32("reward workers");
    if (workers > kMaxCheckpointWorkers) {
      r.fail(std::to_string(workers) + " workers with running returns, at most " +
             std::to_string(kMaxCheckpointWorkers));
    }
    for (std::uint32_t i = 0; i < workers; ++i) {
      const std::string worker = r.string("reward worker name", PolicyFileLimits::kMaxString);
      running_returns[worker] = r.f64("running return");
    }
  }
  r.checkCrc();
  r.expectEnd();

  // Build the new state aside, so that any rejection leaves *this unchanged.
  StochasticPolicy policy = policy_;
  ValueFunction value_function = value_function_;
  RewardNormalizer reward_normalizer = reward_normalizer_;
  try {
    policy.setTheta(theta);
    policy.normalizer().setMoments(count, mean, m2);
    value_function.setState(v);
    if (rewards) reward_normalizer.setState(reward_statistics, running_returns);
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
  policy_ = std::move(policy);
  value_function_ = std::move(value_function);
  reward_normalizer_ = std::move(reward_normalizer);
  value_fit_pending_ = false;
  seed_ = seed;
  policy_version_ = policy_version;
  iteration_ = iteration;
  env_steps_ = env_steps;
}

}  // namespace trpo_ros
