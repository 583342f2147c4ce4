#pragma once
/// @file rollout_ros.h
/// RolloutRos (`rollout_node`, default names /rollout_0 ... /rollout_<N-1>): a rollout
/// worker with its own MuJoCo instance, stepped in-process (a ROS round trip per
/// simulator step would cost milliseconds; a MuJoCo step costs microseconds).
///
/// Protocol with the learner (learner_ros.h):
///  - `policy` (trpo_ros/PolicyParams, latched by the learner): the policy to sample with.
///  - `learner/sample_request` (trpo_ros/SampleRequest, latched): what to sample. Each
///    request message whose version equals the worker's policy is answered by ONE
///    trpo_ros/TrajectoryBatch on `trajectories` (single path or vine, as the request
///    says, sized by it). The learner sends a request again when it hears nothing for a
///    while (its answer may have been lost): a copy of the request being sampled is
///    answered by that batch; a copy of the last one answered, under the same policy
///    message, by sending the same batch again without sampling it again. A new policy
///    message re-arms the last request, so a restarted learner (same latched request,
///    new policy message) is served again, with a new batch.
///  - `~rollout_from_state` (trpo_ros/RolloutFromState): K actions of the current policy
///    at a saved state and their branch returns with common random numbers; the same
///    request (state, K, horizon, seed) gives the same answer.
///
/// Episodes: the worker keeps one sampler (samplers.h) for its whole life, so its
/// environment, its noise streams (seeded by ~seed, the worker id selecting the stream:
/// workers never share noise) and the episode in progress carry over from one batch to
/// the next: a batch continues the episode the last one cut, under the new policy, and
/// reports the return of each episode that ended in it over all the episode's steps. The
/// batches are reproducible given ~seed, ~worker_id and the requests the worker answered.

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>

#include <ros/ros.h>

#include "trpo_ros/ros/sim_state_conversions.h"
#include <trpo_ros/PolicyParams.h>
#include <trpo_ros/RolloutFromState.h>
#include <trpo_ros/SampleRequest.h>
#include <trpo_ros/TrajectoryBatch.h>

#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/samplers.h"

namespace trpo_ros {

/// Parameters of a rollout node, read once at start (private namespace).
struct RolloutSettings {
  std::string task = "cartpole";  ///< ~task: a task name (the file's name when ~task_file is set); policies of another task are rejected
  std::string task_file;           ///< ~task_file: a task file (YAML); overrides ~task
  std::string task_directory;      ///< ~task_directory: folder of <task>.yaml (default: the built-in tasks)
  int seed = 0;                   ///< ~seed: base seed of every noise stream
  int worker_id = 0;              ///< ~worker_id: noise stream of this worker (>= 0, unique per worker)
  double gamma = 0.99;            ///< ~gamma: discount of ~rollout_from_state's branch returns
  /// ~max_rollout_steps: most environment steps one request may cost: K x horizon of a
  /// ~rollout_from_state call, or a SampleRequest's batch (vine: trunks and branches).
  int max_rollout_steps = 10000000;
};

/// The rollout node. Callbacks run in the thread that spins the global queue; sampling
/// runs in a thread of its own, so a batch in progress never delays a callback.
class RolloutRos {
 public:
  /// Reads the settings, loads the task's model (twice: one for batches, one for the
  /// service) and starts the sampling thread.
  /// @throws std::invalid_argument or ModelError (environment.h) on bad settings.
  RolloutRos(ros::NodeHandle node, ros::NodeHandle private_node);
  /// Stops and joins the sampling thread.
  ~RolloutRos();
  RolloutRos(const RolloutRos&) = delete;
  RolloutRos& operator=(const RolloutRos&) = delete;

  const RolloutSettings& settings() const { return settings_; }

 private:
  static RolloutSettings readSettings(const ros::NodeHandle& private_node);

  void onPolicy(const PolicyParams::ConstPtr& msg);
  void onSampleRequest(const SampleRequest::ConstPtr& msg);
  bool onRolloutFromState(RolloutFromState::Request& request,
                          RolloutFromState::Response& response);

  /// (policy message serial, learner run id, policy version, request id): a request of a
  /// new learner run never matches an answer cached for the run before it.
  using RequestKey = std::tuple<std::uint64_t, std::string, std::uint32_t, std::uint32_t>;
  static RequestKey keyOf(const SampleRequest& request, std::uint64_t policy_serial);

  /// Waits for requests and answers them until stop_ is set.
  void samplingLoop();
  /// Waits (up to kSubscriberWaitSeconds) until someone subscribes to /trajectories: at
  /// start-up the first batch is often ready before the learner's connection is made,
  /// and a batch published then is lost until the learner asks again seconds later.
  void waitForSubscriber() const;
  /// One batch for `request` with `policy` into `msg`.
  void sampleBatch(const SampleRequest& request, StochasticPolicy* policy,
                   TrajectoryBatch* msg);
  /// Throws std::invalid_argument unless `contents` is a policy for this task's
  /// observation and action sizes.
  void checkPolicyFits(const PolicyFileContents& contents) const;

  RolloutSettings settings_;
  std::string worker_name_;  ///< the node's name, sent with every batch

  // Shared between the callbacks and the sampling thread, under mutex_.
  std::mutex mutex_;
  std::condition_variable wake_;
  std::shared_ptr<const PolicyFileContents> policy_;  ///< latest policy received
  std::uint64_t policy_serial_ = 0;                   ///< counts policy messages
  SampleRequest request_;                             ///< latest request
  bool answered_ = false;  ///< request_ was answered since the last policy message
  bool sampling_ = false;  ///< a batch for sampling_key_ is being sampled
  RequestKey sampling_key_;
  bool stop_ = false;

  // Sampling thread only.
  std::unique_ptr<Environment> environment_;
  std::unique_ptr<SinglePathSampler> single_path_;  ///< of the mode last asked for
  std::unique_ptr<VineSampler> vine_;
  std::thread sampling_thread_;

  // ~rollout_from_state only (its own model, so it never disturbs a batch).
  std::unique_ptr<Environment> service_environment_;
  std::unique_ptr<VineSampler> service_sampler_;
  std::unique_ptr<StochasticPolicy> service_policy_;
  std::uint64_t service_policy_serial_ = 0;

  ros::Publisher trajectory_publisher_;
  ros::Subscriber policy_subscriber_;
  ros::Subscriber request_subscriber_;
  ros::ServiceServer rollout_service_;
};

}  // namespace trpo_ros
