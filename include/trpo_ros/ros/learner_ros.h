#pragma once
/// @file learner_ros.h
/// LearnerRos (`learner_node`, default name /learner): the TRPO learner of the training
/// graph. It owns a core Trainer (trainer.h) and, per iteration:
///  1. gathers experience of the current policy version: it publishes (latched) a
///     trpo_ros/SampleRequest on `~sample_request` asking each rollout worker for an
///     equal share of the batch, and collects the trpo_ros/TrajectoryBatch answers on
///     `trajectories` until the batch size is reached (single path: environment steps;
///     vine: Q-values). The first request of an iteration is split over the workers that
///     answered the previous one, whether their batch was used or came after the batch
///     was full (~workers, or the registered publishers, before any answer); workers
///     continue their episodes across batches (rollout_ros.h), so the share's length does
///     not change the states sampled. While data is missing it asks again for the rest, split over the
///     workers that answered: when all asked workers answered (a share is capped at
///     ~max_request_steps), or when some answered and the others are late by more than
///     max(1 s, twice the first answer's time) (a killed worker stays registered with the
///     master, so lateness, not the publisher count, says it is gone). When no batch
///     at all arrives for 2 s, it publishes the current request again: a request or a
///     batch lost to a connection not made yet (a worker or a learner just started) is
///     recovered, and a worker that already answered sends its answer again (the
///     learner keeps one per worker and request). So workers may join or leave at any
///     time. Batches of another version, request or run (each start of the learner
///     stamps its requests with a new random run_id that workers echo; a stale worker
///     of an earlier launch on the same master sends another) are dropped. Every other
///     batch is screened before it can touch the state (experience_screen.h, bounds of
///     experience_bounds.h): a value beyond what the task can produce, or distributions
///     that are not the claimed version's, reject the batch with the worker named (in
///     the log, and in the ~update answer if the iteration fails);
///  2. runs ONE Trainer update on the batches (sorted by request and worker, so the
///     result does not depend on arrival order): the policy step, then the value fit;
///  3. appends a row to `<output>/progress.csv`, writes `<output>/checkpoint.bin` and
///     `<output>/policy.trpo` (both atomically: a crash leaves the old file or the new
///     one), then publishes the new policy on `policy` (latched) and the stats on
///     `~stats`. With ~overlap_value_fit (default) and another iteration to follow
///     (~auto, an ~update or ~train goal of several), the new policy is published and
///     the next batch requested as soon as the policy step is done, and the value
///     function is fitted while the workers sample; the files are written after the
///     fit as without the overlap, with the same bytes (the fit only changes the next
///     iteration's advantages). So /policy may be one version ahead of checkpoint.bin
///     for the length of one value fit: a learner killed then resumes from the
///     checkpoint's iteration and redoes the next one on new batches; a fit or a write
///     that fails publishes the previous policy again (all or nothing, below).
/// An iteration is all or nothing (commitIteration): it fails, changing nothing (trainer,
/// normaliser, value function, version, published policy, files), when no batch arrives
/// for ~timeout seconds, when the update throws or would make the state non-finite, or
/// when an output cannot be written (iteration_outputs.h); the ~update answer says why.
/// No exception leaves a callback or service.
///
/// progress.csv: a header, then one row per iteration with the trpo_ros/TrainingStats
/// fields (TrainingStats.msg documents each) and wall_seconds, the wall time since
/// training started (summed over resumed runs): iteration, policy_version, env_steps,
/// episodes, wall_seconds, mean_return, kl, max_kl, entropy, surrogate_before,
/// surrogate_after, surrogate_improvement, expected_improvement, cg_iterations,
/// cg_residual, line_search_steps, step_accepted (0/1), value_loss, sampling_seconds,
/// update_seconds. Numbers are written with 17 significant digits (exact doubles); a
/// mean_return of an iteration without a completed episode is "nan".
///
/// Services: `~update` (trpo_ros/Update: run N iterations now), `~save_policy`
/// (trpo_ros/SavePolicy: write the current policy file anywhere). Action: `~train`
/// (trpo_ros/Train, train_action_server.h: N iterations with per-iteration feedback,
/// cancellable between iterations). Diagnostics on /diagnostics (learner_diagnostics.h).
/// With ~auto the node trains until ~iterations are done, then shuts down (train.launch
/// marks it required, so the launch ends with it). An auto training whose iterations
/// keep failing (no workers: each attempt waits ~timeout; rejected batches) stops after
/// ~max_failed_iterations consecutive failures with an error naming the last cause, and
/// the node exits with status 1.
///
/// Resume: when <output>/checkpoint.bin exists at start, the trainer is restored from it
/// (bit-identical policy, value function, normaliser and counters), progress.csv is cut
/// back to the checkpoint's iteration, temporary files of writes a crash cut short are
/// removed, and training continues from there (with ~auto, up to the ~iterations of
/// this start: a larger number extends the training; one already reached exits at once).
/// `<output>/settings.yaml` records what the run trains with (task, mode, seed and every
/// config parameter but total_steps and iterations, one "key: value" line each); a
/// checkpoint whose recorded settings differ from this start's is refused, with an
/// error naming each difference, unless ~resume is true.
///
/// Threads: services and the auto-training thread never block the trajectory
/// subscriber, which has its own callback queue and spinner.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <trpo_ros/SampleRequest.h>
#include <trpo_ros/SavePolicy.h>
#include <trpo_ros/TrainingStats.h>
#include <trpo_ros/TrajectoryBatch.h>
#include <trpo_ros/Update.h>

#include "trpo_ros/core/experience_screen.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/core/trainer.h"
#include "trpo_ros/ros/batch_conversions.h"
#include "trpo_ros/ros/learner_diagnostics.h"
#include "trpo_ros/ros/train_action_server.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/training_parameters.h"

namespace trpo_ros {

/// Parameters of the learner, read once at start (private namespace; the config/*.yaml
/// files document each knob). The training knobs (~iterations, ~total_steps, ~policy/...,
/// ~batch_steps, ~vine/..., ~gamma, ~trpo/..., ~value_function/...) are the base
/// TrainingParameters, read through forEachTrainingParameter (training_parameters.h);
/// the others say how this node runs.
struct LearnerSettings : TrainingParameters {
  /// ~policy/hidden_sizes defaults to [64, 64] here (TrainingParameters': [], linear).
  LearnerSettings() { policy.hidden_sizes = {64, 64}; }

  std::string task = "cartpole";     ///< ~task: a task name (config/tasks/<task>.yaml); the file's name when ~task_file is set
  std::string task_file;           ///< ~task_file: a task file (YAML); overrides ~task
  std::string task_directory;      ///< ~task_directory: folder of <task>.yaml (default: the built-in tasks)
  std::string mode = "single_path";  ///< ~mode: "single_path" or "vine"
  int seed = 0;                      ///< ~seed: policy and value initialisation, FVP subsamples
  bool auto_train = false;           ///< ~auto: train ~iterations by itself, then shut down
  std::string output;                ///< ~output: folder of progress.csv, policy and checkpoint ("": none)
  double timeout = 60.0;             ///< ~timeout: seconds without any batch before an iteration fails
  /// ~workers: rollout workers expected (train.launch sets it), over which the first
  /// request is split; 0: the workers registered on the topic.
  int workers = 0;
  bool resume = false;               ///< ~resume: resume a checkpoint made with other settings
  int max_request_steps = 50000;     ///< ~max_request_steps: most steps asked of one worker at once
  /// ~max_failed_iterations: with ~auto, consecutive failed iterations after which the
  /// learner stops (error, exit status 1) instead of trying again; with the default
  /// ~timeout of 60 s a graph without workers gives up after about 3 minutes.
  int max_failed_iterations = 3;
  /// ~overlap_value_fit: publish the policy and request the next batch before the value
  /// fit, which then runs while the workers sample (results unchanged, bit for bit).
  bool overlap_value_fit = true;
};

/// The learner node.
class LearnerRos {
 public:
  /// Reads the settings, builds (or resumes) the trainer, publishes the current policy,
  /// starts the trajectory spinner and, with ~auto, the training thread.
  /// @throws std::invalid_argument, ModelError or PolicyFileError on bad settings or an
  ///         unusable output folder (a checkpoint that does not fit is never overwritten).
  LearnerRos(ros::NodeHandle node, ros::NodeHandle private_node);
  /// Stops the training thread and the spinner.
  ~LearnerRos();
  LearnerRos(const LearnerRos&) = delete;
  LearnerRos& operator=(const LearnerRos&) = delete;

  const LearnerSettings& settings() const { return settings_; }

  /// One iteration: gather, update, write, publish the policy and the stats, all or
  /// nothing (commitIteration). Serialised with other calls.
  /// @return false with *error set if it failed; nothing changed then.
  /// @param another  another iteration follows at once: with ~overlap_value_fit the next
  ///                 batch is requested before this iteration's value fit.
  bool runIteration(bool another, TrainingStats* stats, std::string* error);

  /// True once auto training gave up after ~max_failed_iterations failures (the node
  /// should exit with a failure status).
  bool failed() const { return gave_up_; }

 private:
  static LearnerSettings readSettings(const ros::NodeHandle& private_node);

  /// Loads the checkpoint of ~output if there is one and cuts progress.csv to it.
  void resumeOrStart();
  /// The current policy as a file, with task, joints, bounds and version.
  PolicyFileContents currentPolicy() const;
  /// `trainer`'s policy as a file, with task, joints, bounds and version.
  PolicyFileContents policyOf(const Trainer& trainer) const;
  /// Publishes `contents` on /policy and keeps it for ~save_policy.
  void publishPolicy(PolicyFileContents contents);
  /// Appends the progress row and replaces the policy file and the checkpoint with
  /// `next`'s, all or nothing (iteration_outputs.h). @throws PolicyFileError.
  void writeOutputs(const Trainer& next, const TrainingStats& stats,
                    const std::vector<std::uint8_t>& policy_bytes);
  /// Updates a copy of the trainer on `batches`, writes the outputs, then makes the copy
  /// the trainer and publishes its policy and `stats`. All or nothing: on any failure
  /// (non-finite result, exception, I/O error) nothing changed and *error says why.
  /// With `another` and ~overlap_value_fit the policy is published and the next gathering
  /// begun (prefetched_) before the value fit; a later failure takes both back.
  bool commitIteration(const std::vector<ExperienceBatch>& batches, double sampling_seconds,
                       bool another, TrainingStats* stats, std::string* error);

  /// Starts gathering the batch of `trainer`'s policy version: resets the collection and
  /// publishes the first request. Caller holds data_mutex_.
  void beginGatherLocked(const Trainer& trainer);
  /// Waits for the current version's batch, asking the workers for it.
  /// @return false with *error explaining why (timeout, shutdown) if it failed.
  bool gather(std::vector<ExperienceBatch>* batches, double* seconds, std::string* error);
  /// Publishes request `request_id` for `amount` (steps or Q-values) split over
  /// `workers` (>= 1) workers. Caller holds data_mutex_.
  void requestLocked(std::uint32_t request_id, std::uint64_t amount, std::uint64_t workers);
  /// Publishes the current request again. Caller holds data_mutex_.
  void resendLocked();
  void publishIdle();
  /// Environment steps (single path) or Q-values (vine) a batch contributes.
  std::uint64_t amountOf(const TrajectoryBatch& msg) const;
  std::uint64_t batchAmount() const;

  void onTrajectories(const TrajectoryBatch::ConstPtr& msg);
  void receiveBatch(const TrajectoryBatch::ConstPtr& msg);
  bool onUpdate(Update::Request& request, Update::Response& response);
  bool update(const Update::Request& request, Update::Response& response);
  bool onSavePolicy(SavePolicy::Request& request, SavePolicy::Response& response);
  void autoTrain();
  /// runIteration, counted for diagnostics and ~max_failed_iterations.
  bool iterate(bool another, TrainingStats* stats, std::string* error);

  LearnerSettings settings_;
  BatchShape shape_;
  /// The task: its policy files' joints, control range and recipe (deployablePolicy).
  std::unique_ptr<const Environment> environment_;
  std::string progress_path_, checkpoint_path_, policy_path_;

  std::mutex train_mutex_;  ///< one iteration at a time; guards trainer_ and the files
  std::unique_ptr<Trainer> trainer_;
  double wall_offset_ = 0.0;  ///< wall_seconds of the last row of a resumed run
  ros::WallTime start_time_;

  std::mutex policy_mutex_;  ///< guards policy_
  PolicyFileContents policy_;  ///< the published policy, for ~save_policy

  // The collection in progress, under data_mutex_.
  std::mutex data_mutex_;
  std::condition_variable data_arrived_;
  bool collecting_ = false;
  /// The collection was begun by commitIteration before the value fit; gather() takes
  /// it over instead of starting another.
  bool prefetched_ = false;
  std::uint32_t collect_version_ = 0;
  std::uint32_t request_id_ = 0;        ///< current request of this version
  SampleRequest request_;               ///< the message of request_id_
  ros::WallTime sent_time_;             ///< when request_ was last published
  std::uint64_t sends_ = 0;             ///< request messages published in this gathering
  std::uint64_t resends_ = 0;           ///< of them, sent again after ~2 s of silence
  std::uint64_t collected_ = 0;         ///< amount gathered so far
  std::vector<std::pair<std::pair<std::uint32_t, std::string>, ExperienceBatch>> batches_;
  std::set<std::pair<std::uint32_t, std::string>> answered_;  ///< (request, worker)
  std::set<std::string> responders_;  ///< workers that answered this version, used or not
  ros::WallTime request_time_;             ///< when request_id_ was published
  std::uint64_t expected_answers_ = 1;     ///< workers request_id_ was split over
  std::uint64_t answers_this_request_ = 0;
  double first_answer_seconds_ = 0.0;      ///< latency of the first answer to request_id_
  ros::WallTime last_batch_time_;
  ros::WallTime gather_start_;             ///< when this version's first request went out
  std::uint64_t last_workers_ = 0;         ///< workers that answered the last gathering (used or not)
  std::uint64_t dropped_ = 0;  ///< batches of other versions or requests
  std::string senders_;        ///< workers of the last gathering's batches, for messages
  std::uint64_t rejected_ = 0;  ///< batches of this gathering rejected by the screening
  std::string last_rejection_;  ///< "worker: reason" of the last of them
  /// The policy of the version being gathered, for screenExperience (a copy: the
  /// trainer may change while a late batch is screened).
  std::shared_ptr<const StochasticPolicy> screen_policy_;
  ExperienceBounds bounds_;  ///< what the task can produce (experience_bounds.h)
  std::string run_id_;       ///< stamped on every SampleRequest, echoed by workers

  std::thread auto_thread_;
  bool stopping_ = false;
  std::mutex failures_mutex_;
  int consecutive_failures_ = 0;  ///< failed iterations since the last success (failures_mutex_)
  std::atomic<bool> gave_up_{false};

  ros::CallbackQueue trajectory_queue_;
  std::unique_ptr<ros::AsyncSpinner> trajectory_spinner_;
  ros::Publisher policy_publisher_;
  ros::Publisher request_publisher_;
  ros::Publisher stats_publisher_;
  ros::Subscriber trajectory_subscriber_;
  ros::ServiceServer update_service_;
  ros::ServiceServer save_policy_service_;
  std::unique_ptr<LearnerDiagnostics> diagnostics_;
  std::unique_ptr<TrainActionServer> train_action_;
};

}  // namespace trpo_ros
