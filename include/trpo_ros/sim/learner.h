#pragma once
/// @file learner.h
/// The TRPO learner of the training graph without ROS (LearnerRos, learner_ros.h, is
/// its node): per iteration it collects the current policy version's batch from the
/// workers (batch_collector.h), runs ONE Trainer update on it, writes the run folder
/// (run_folder.h) and publishes the new policy, all or nothing: an iteration that fails
/// (no batch within the timeout, an update that throws or is not finite, an output that
/// cannot be written) changes nothing (trainer, version, published policy, files).
///
/// With overlap_value_fit and another iteration to follow, the new policy is published
/// and the next batch requested right after the policy step, and the value function is
/// fitted while the workers sample. The fit only changes the next iteration's
/// advantages, so every result and file is the same, bit for bit; the files are still
/// written after the fit, so the published policy runs one version ahead of
/// checkpoint.bin for the length of the fit. A fit or write that fails publishes the
/// previous policy again and cancels the early request.
///
/// Resume: when the run folder holds a checkpoint, the trainer is restored from it, a
/// checkpoint whose recorded settings differ is refused (each difference named) unless
/// `resume` is set, and progress.csv is cut back to the checkpoint's iteration.

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/core/trainer.h"
#include "trpo_ros/sim/batch_collector.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/run_folder.h"
#include "trpo_ros/sim/training_parameters.h"

namespace trpo_ros {

/// The learner's settings (the node's private parameters, named after the ~ below; the
/// config/*.yaml files document each). The training knobs are the base
/// TrainingParameters (training_parameters.h); the others say how the learner runs.
struct LearnerSettings : TrainingParameters {
  /// ~policy/hidden_sizes defaults to [64, 64] here (TrainingParameters': [], linear).
  LearnerSettings() { policy.hidden_sizes = {64, 64}; }

  std::string task = "cartpole";     ///< ~task: a task name (config/tasks/<task>.yaml); the file's name when ~task_file is set
  std::string task_file;             ///< ~task_file: a task file (YAML); overrides ~task
  std::string task_directory;        ///< ~task_directory: folder of <task>.yaml (default: the built-in tasks)
  std::string mode = "single_path";  ///< ~mode: "single_path" or "vine"
  int seed = 0;                      ///< ~seed: policy and value initialisation, FVP subsamples
  bool auto_train = false;           ///< ~auto: train ~iterations by itself, then shut down
  std::string output;                ///< ~output: the run folder ("": none)
  double timeout = 60.0;             ///< ~timeout: s without any batch before an iteration fails
  /// ~workers: rollout workers expected, over which the first request is split; 0: the
  /// workers registered on the topic.
  int workers = 0;
  bool resume = false;               ///< ~resume: resume a checkpoint made with other settings
  int max_request_steps = 50000;     ///< ~max_request_steps: most steps asked of one worker at once
  /// ~max_failed_iterations: with ~auto, consecutive failed iterations after which the
  /// learner stops (error, exit status 1); with the default ~timeout of 60 s a graph
  /// without workers gives up after about 3 minutes.
  int max_failed_iterations = 3;
  /// ~overlap_value_fit: publish the policy and request the next batch before the value
  /// fit, which then runs while the workers sample (results unchanged, bit for bit).
  bool overlap_value_fit = true;
};

/// @throws std::invalid_argument naming the first setting out of range.
void checkLearnerSettings(const LearnerSettings& settings);

/// What a checkpoint must have been trained with to be resumed without ~resume: task,
/// task_file, mode, seed and every training parameter but the budget (total_steps,
/// iterations: resuming to train longer is what a resume is for).
RunSettings runSettings(const LearnerSettings& settings);

/// The node around the learner: how it publishes and logs.
struct LearnerHooks {
  std::function<void(const PolicyFileContents&)> publish_policy;
  std::function<void(const BatchRequest&)> publish_request;
  std::function<std::uint64_t()> registered_workers;  ///< workers publishing batches
  std::function<bool()> running;                      ///< false once shutting down
  std::function<void(const std::string&)> info, warn, debug;
  std::string topic = "trajectories";                 ///< of the batches, for messages
};

/// One committed iteration.
struct LearnerIteration {
  IterationResult result;
  double sampling_seconds = 0.0;  ///< s from the first request to the complete batch
};

class Learner {
 public:
  /// Checks the settings, loads the task, builds the trainer, opens the run folder
  /// (resuming its checkpoint) and publishes the current policy and an idle request.
  /// settings.iterations 0 becomes ceil(total_steps / steps per iteration).
  /// @throws std::invalid_argument (ModelError, CheckpointError, FileError) on bad
  ///         settings or an unusable run folder; a checkpoint that does not fit is
  ///         never overwritten.
  Learner(LearnerSettings settings, LearnerHooks hooks);

  const LearnerSettings& settings() const { return settings_; }
  const Environment& environment() const { return *environment_; }
  const PolicyArchitecture& architecture() const { return architecture_; }
  int numPolicyParameters() const { return num_policy_parameters_; }
  /// "" without a run folder.
  std::string policyPath() const;
  std::string checkpointPath() const;

  /// A copy of the current policy (thread-safe).
  StochasticPolicy policy() const;
  /// Iterations done, the policy version, environment steps (thread-safe).
  std::uint64_t iteration() const;
  std::uint32_t policyVersion() const;
  std::uint64_t envSteps() const;

  /// One iteration: collect, update, write, publish the policy; all or nothing.
  /// Serialised with other calls. `another`: another iteration follows at once (with
  /// overlap_value_fit, its batch is requested before this iteration's value fit).
  /// @return false with *error set if it failed; nothing changed then.
  bool runIteration(bool another, LearnerIteration* iteration, std::string* error);

  /// The policy last published (for ~save_policy).
  PolicyFileContents publishedPolicy() const;
  /// Workers that answered the last collection (used or not).
  std::uint64_t lastWorkers() const { return collector_->lastWorkers(); }
  /// BatchCollector::receive, for the node's batch callback.
  BatchCollector& collector() { return *collector_; }
  /// Ends waits: runIteration returns false.
  void stop() { collector_->stop(); }

 private:
  void resumeOrStart();
  PolicyFileContents policyOf(const Trainer& trainer) const;
  void publishPolicy(PolicyFileContents contents);
  bool commitIteration(const std::vector<ExperienceBatch>& batches, double sampling_seconds,
                       bool another, LearnerIteration* iteration, std::string* error);

  LearnerSettings settings_;
  LearnerHooks hooks_;
  /// The task: its policy files' joints, control range and recipe (deployablePolicy).
  std::unique_ptr<const Environment> environment_;
  PolicyArchitecture architecture_;
  int num_policy_parameters_ = 0;
  std::unique_ptr<RunFolder> folder_;  ///< null without ~output
  std::unique_ptr<BatchCollector> collector_;
  double start_time_ = 0.0;   ///< steady clock s at construction
  double wall_offset_ = 0.0;  ///< wall_seconds of the last row of a resumed run

  mutable std::mutex train_mutex_;  ///< one iteration at a time; guards trainer_ and the files
  std::unique_ptr<Trainer> trainer_;

  mutable std::mutex policy_mutex_;  ///< guards policy_
  PolicyFileContents policy_;        ///< the published policy
};

}  // namespace trpo_ros
