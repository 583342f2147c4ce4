#include "trpo_ros/sim/learner.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "trpo_ros/sim/deployable_policy.h"
#include "trpo_ros/sim/experience_bounds.h"

namespace trpo_ros {
namespace {

void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument(message);
}

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// One setting of the run as text; a double in the fewest digits that read back exactly.
std::string settingText(double v) {
  char text[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(text, sizeof(text), "%.*g", digits, v);
    if (std::strtod(text, nullptr) == v) break;
  }
  return text;
}
std::string settingText(int v) { return std::to_string(v); }
std::string settingText(bool v) { return v ? "true" : "false"; }
std::string settingText(const std::vector<int>& v) {
  std::string text = "[";
  for (std::size_t i = 0; i < v.size(); ++i) text += (i ? ", " : "") + std::to_string(v[i]);
  return text + "]";
}
std::string settingText(StepRule rule) {
  switch (rule) {
    case StepRule::kTrpo: return "trpo";
    case StepRule::kNaturalGradientFixedStep: return "natural_gradient";
    case StepRule::kEmpiricalFisher: return "empirical_fisher";
    case StepRule::kMaxKl: return "max_kl";
  }
  return "unknown";
}

}  // namespace

void checkLearnerSettings(const LearnerSettings& s) {
  require(s.mode == "single_path" || s.mode == "vine",
          "~mode must be single_path or vine, got '" + s.mode + "'");
  require(s.seed >= 0, "~seed must be >= 0");
  require(s.iterations >= 0, "~iterations must be >= 0 (0: from ~total_steps)");
  require(std::isfinite(s.total_steps) && s.total_steps > 0.0, "~total_steps must be > 0");
  require(std::isfinite(s.timeout) && s.timeout > 0.0, "~timeout must be > 0 seconds");
  require(s.workers >= 0, "~workers must be >= 0 (0: those registered)");
  require(s.batch_steps >= 1, "~batch_steps must be >= 1");
  require(s.max_request_steps >= 1, "~max_request_steps must be >= 1");
  require(s.max_failed_iterations >= 1, "~max_failed_iterations must be >= 1");
  require(s.vine.num_trunks >= 1 && s.vine.trunk_length >= 1 && s.vine.rollout_length >= 1 &&
              s.vine.actions_per_state >= 1 &&
              s.vine.q_values_per_batch >= s.vine.actions_per_state,
          "~vine/trunks, trunk_length, rollout_length and actions_per_state must be >= 1 and "
          "~vine/q_values >= actions_per_state");
  require(static_cast<double>(s.vine.q_values_per_batch) / s.vine.actions_per_state <=
              static_cast<double>(s.vine.num_trunks) * s.vine.trunk_length,
          "~vine/q_values / actions_per_state (the rollout set) must not exceed the trunk "
          "states, trunks x trunk_length");
  for (int h : s.policy.hidden_sizes) require(h >= 1, "~policy/hidden_sizes entries must be >= 1");
  require(s.mode == "single_path" || !s.trainer.reward_normalization.enabled,
          "~reward_normalization/enabled is for mode single_path only");
  const std::string trainer_problem = trainerSettingsProblem(s.trainer);
  require(trainer_problem.empty(), "~" + trainer_problem);
}

RunSettings runSettings(const LearnerSettings& settings) {
  LearnerSettings s = settings;  // forEachTrainingParameter visits mutable fields
  RunSettings run = {{"task", s.task}, {"task_file", s.task_file}, {"mode", s.mode},
                     {"seed", std::to_string(s.seed)}};
  forEachTrainingParameter(&s, [&run](const char* name, auto* field) {
    const std::string key = name;
    if (key != "total_steps" && key != "iterations") run.emplace_back(key, settingText(*field));
  });
  return run;
}

Learner::Learner(LearnerSettings settings, LearnerHooks hooks)
    : settings_(std::move(settings)), hooks_(std::move(hooks)), start_time_(steadySeconds()) {
  checkLearnerSettings(settings_);
  EnvironmentSettings environment_settings;
  environment_settings.task = settings_.task;
  environment_settings.task_file = settings_.task_file;
  environment_settings.task_directory = settings_.task_directory;
  environment_ = std::make_unique<const Environment>(environment_settings);
  const Environment& environment = *environment_;
  settings_.task = environment.task().name;  // a task file names its own task

  architecture_ = settings_.policy;
  architecture_.distribution = environment.isDiscrete() ? "categorical" : "gaussian";
  architecture_.observation_size = environment.observationSize();
  architecture_.action_size =
      environment.isDiscrete() ? environment.numActions() : environment.actionSize();
  if (settings_.mode == "vine" && environment.isDiscrete()) {
    require(settings_.vine.actions_per_state == environment.numActions(),
            "~vine/actions_per_state must equal the " + std::to_string(environment.numActions()) +
                " actions of task " + settings_.task + " (eq. 15: one branch per action)");
  }
  trainer_ = std::make_unique<Trainer>(architecture_, settings_.trainer,
                                       static_cast<std::uint64_t>(settings_.seed));
  num_policy_parameters_ = trainer_->policy().numParameters();

  if (settings_.iterations == 0) {
    const double per_iteration =
        settings_.mode == "single_path"
            ? settings_.batch_steps
            : static_cast<double>(settings_.vine.num_trunks) * settings_.vine.trunk_length +
                  static_cast<double>(settings_.vine.q_values_per_batch) *
                      settings_.vine.rollout_length;
    settings_.iterations = static_cast<int>(std::ceil(settings_.total_steps / per_iteration));
  }

  BatchCollectorSettings collection;
  collection.vine = settings_.mode == "vine";
  collection.batch_steps = settings_.batch_steps;
  collection.vine_settings = settings_.vine;
  collection.vine_settings.gamma = settings_.trainer.gamma;  // of the branch returns
  collection.max_request_steps = settings_.max_request_steps;
  collection.workers = settings_.workers;
  collection.timeout = settings_.timeout;
  collection.run_id = newRunId();
  collection.bounds = experienceBounds(environment, settings_.vine.rollout_length);
  collection.task = settings_.task;
  collection.topic = hooks_.topic;
  BatchCollectorHooks collector_hooks;
  collector_hooks.publish = hooks_.publish_request;
  collector_hooks.registered_workers = hooks_.registered_workers;
  collector_hooks.running = hooks_.running;
  collector_hooks.debug = hooks_.debug;
  collector_ = std::make_unique<BatchCollector>(std::move(collection), std::move(collector_hooks));

  resumeOrStart();
  collector_->idle(trainer_->policyVersion());
  publishPolicy(policyOf(*trainer_));
}

void Learner::resumeOrStart() {
  if (settings_.output.empty()) {
    if (hooks_.warn) {
      hooks_.warn("~output is empty: no progress.csv, policy file or checkpoint will be "
                  "written (use ~save_policy)");
    }
    return;
  }
  folder_ = std::make_unique<RunFolder>(settings_.output);
  const RunSettings run = runSettings(settings_);
  if (folder_->hasCheckpoint()) {
    if (!folder_->hasSettings()) {
      if (hooks_.warn) {
        hooks_.warn(folder_->settingsPath() + " is missing: cannot check that " +
                    folder_->checkpointPath() + " was made with these settings");
      }
    } else {
      const std::string differences =
          folder_->settingsDifferences(run, runSettings(LearnerSettings()));
      if (!differences.empty() && !settings_.resume) {
        throw std::invalid_argument(
            folder_->checkpointPath() + " was made with other settings: " + differences +
            "; refusing to resume it. Set ~resume true (./trpo train --resume, resume:=true) "
            "to continue it with these settings, or choose another ~output");
      }
      if (!differences.empty() && hooks_.warn) {
        hooks_.warn("~resume is true: continuing " + folder_->checkpointPath() +
                    " with other settings: " + differences);
      }
    }
    trainer_->loadCheckpoint(folder_->checkpointPath());
    if (hooks_.info) {
      hooks_.info("resumed from " + folder_->checkpointPath() + " at iteration " +
                  std::to_string(trainer_->iteration()) + ", policy version " +
                  std::to_string(trainer_->policyVersion()) + ", " +
                  std::to_string(trainer_->envSteps()) + " environment steps");
    }
  }
  // Rows after the checkpoint's iteration (written just before a crash) are redone.
  if (folder_->cutProgress(trainer_->iteration(), &wall_offset_) && hooks_.info) {
    hooks_.info("cut " + folder_->progressPath() + " back to iteration " +
                std::to_string(trainer_->iteration()));
  }
  if (trainer_->iteration() > 0) savePolicyFile(folder_->policyPath(), policyOf(*trainer_));
  folder_->writeSettings(run);
}

std::string Learner::policyPath() const { return folder_ ? folder_->policyPath() : ""; }
std::string Learner::checkpointPath() const { return folder_ ? folder_->checkpointPath() : ""; }

StochasticPolicy Learner::policy() const {
  std::lock_guard<std::mutex> lock(train_mutex_);
  return trainer_->policy();
}

std::uint64_t Learner::iteration() const {
  std::lock_guard<std::mutex> lock(train_mutex_);
  return trainer_->iteration();
}
std::uint32_t Learner::policyVersion() const {
  std::lock_guard<std::mutex> lock(train_mutex_);
  return trainer_->policyVersion();
}
std::uint64_t Learner::envSteps() const {
  std::lock_guard<std::mutex> lock(train_mutex_);
  return trainer_->envSteps();
}

PolicyFileContents Learner::policyOf(const Trainer& trainer) const {
  return deployablePolicy(*environment_, trainer.policy(), trainer.policyVersion());
}

PolicyFileContents Learner::publishedPolicy() const {
  std::lock_guard<std::mutex> lock(policy_mutex_);
  return policy_;
}

void Learner::publishPolicy(PolicyFileContents contents) {
  hooks_.publish_policy(contents);
  std::lock_guard<std::mutex> lock(policy_mutex_);
  policy_ = std::move(contents);
}

bool Learner::runIteration(bool another, LearnerIteration* iteration, std::string* error) {
  std::lock_guard<std::mutex> lock(train_mutex_);
  std::vector<ExperienceBatch> batches;
  double sampling_seconds = 0.0;
  if (!collector_->collect(trainer_->policyVersion(), trainer_->policy(), &batches,
                           &sampling_seconds, error)) {
    return false;
  }
  return commitIteration(batches, sampling_seconds, another, iteration, error);
}

bool Learner::commitIteration(const std::vector<ExperienceBatch>& batches,
                              double sampling_seconds, bool another, LearnerIteration* iteration,
                              std::string* error) {
  // The update runs on a copy of the trainer, the new policy is checked as a policy
  // file, and the outputs are written; only then does the copy replace the trainer.
  auto next = std::make_unique<Trainer>(*trainer_);
  next->takeBuffers(trainer_.get());  // a cache, megabytes at large batches: moved, not copied
  const auto failed = [&](const std::exception& e) {
    trainer_->takeBuffers(next.get());
    *error = "the update of policy version " + std::to_string(trainer_->policyVersion()) +
             " on the batches of " + collector_->senders() + " failed, nothing changed: " +
             e.what();
    return false;
  };
  IterationResult result;
  PolicyFileContents contents;
  std::vector<std::uint8_t> policy_bytes;
  try {
    result = next->updatePolicy(batches);
    contents = policyOf(*next);
    policy_bytes = encodePolicyFile(contents);  // a valid policy file before anyone sees it
  } catch (const std::exception& e) {
    return failed(e);
  }
  const bool early = settings_.overlap_value_fit && another;
  if (early) {
    publishPolicy(contents);
    collector_->begin(next->policyVersion(), next->policy(), /*prefetch=*/true);
  }
  try {
    next->fitValueFunction(&result);
    if (folder_) {
      const double wall = wall_offset_ + (steadySeconds() - start_time_);
      folder_->writeIteration(result, wall, sampling_seconds, policy_bytes,
                              next->checkpointBytes());
    }
  } catch (const std::exception& e) {
    if (early) {
      collector_->cancel();
      collector_->idle(trainer_->policyVersion());
      publishPolicy(policyOf(*trainer_));
    }
    return failed(e);
  }
  trainer_ = std::move(next);
  if (!early) publishPolicy(contents);
  iteration->result = result;
  iteration->sampling_seconds = sampling_seconds;
  return true;
}

}  // namespace trpo_ros
