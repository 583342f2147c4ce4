#include "trpo_ros/ros/rollout_ros.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "trpo_ros/ros/batch_conversions.h"
#include "trpo_ros/ros/parameters.h"
#include "trpo_ros/ros/policy_conversions.h"

namespace trpo_ros {
namespace {

constexpr char kLog[] = "rollout";
constexpr double kSubscriberWaitSeconds = 2.0;

// Environment of the node's task; `stream` separates its reset noise from others'.
std::unique_ptr<Environment> makeEnvironment(const RolloutSettings& s, std::uint64_t stream) {
  EnvironmentSettings environment;
  environment.task = s.task;
  environment.task_file = s.task_file;
  environment.task_directory = s.task_directory;
  environment.seed = static_cast<std::uint64_t>(s.seed);
  environment.stream = stream;
  return std::make_unique<Environment>(environment);
}

// Environment steps a request costs to sample: a single-path batch, or the vine's trunks
// plus one branch of rollout_length steps per Q-value. 64-bit: the fields are 32-bit.
std::uint64_t requestedSteps(const SampleRequest& request) {
  if (request.mode == "vine") {
    return std::uint64_t{request.vine_trunks} * request.vine_trunk_length +
           std::uint64_t{request.vine_q_values} * request.vine_rollout_length;
  }
  return request.steps;
}

}  // namespace

RolloutSettings RolloutRos::readSettings(const ros::NodeHandle& private_node) {
  RolloutSettings s;
  ParameterReader p(private_node);
  p.read("task", &s.task);
  p.read("task_file", &s.task_file);
  p.read("task_directory", &s.task_directory);
  p.read("seed", &s.seed);
  p.read("worker_id", &s.worker_id);
  p.read("gamma", &s.gamma);
  p.read("max_rollout_steps", &s.max_rollout_steps);
  if (s.seed < 0) throw std::invalid_argument("~seed must be >= 0");
  if (s.worker_id < 0) throw std::invalid_argument("~worker_id must be >= 0");
  if (!(s.gamma >= 0.0 && s.gamma <= 1.0)) throw std::invalid_argument("~gamma must be in [0, 1]");
  if (s.max_rollout_steps < 1) throw std::invalid_argument("~max_rollout_steps must be >= 1");
  return s;
}

RolloutRos::RolloutRos(ros::NodeHandle node, ros::NodeHandle private_node)
    : settings_(readSettings(private_node)), worker_name_(ros::this_node::getName()) {
  const auto worker = static_cast<std::uint64_t>(settings_.worker_id);
  environment_ = makeEnvironment(settings_, worker);
  settings_.task = environment_->task().name;  // a task file names its own task
  // The service's model: its own reset-noise stream (it restores states, never resets).
  service_environment_ = makeEnvironment(settings_, worker + (1ULL << 32));
  VineSettings service;  // only rolloutFromState is used: the batch sizes do not matter
  if (service_environment_->isDiscrete()) {
    service.actions_per_state = service_environment_->numActions();
  }
  service.gamma = settings_.gamma;
  service.seed = static_cast<std::uint64_t>(settings_.seed);
  service.worker_id = worker;
  service_sampler_ = std::make_unique<VineSampler>(service_environment_.get(), service);

  ROS_INFO_STREAM_NAMED(kLog, worker_name_
                                  << ": task " << settings_.task << " (model "
                                  << environment_->modelFile() << "), observation "
                                  << environment_->observationSize() << ", action "
                                  << environment_->actionSize() << "; seed " << settings_.seed
                                  << ", worker_id " << settings_.worker_id << ", gamma "
                                  << settings_.gamma << ", max_rollout_steps "
                                  << settings_.max_rollout_steps);

  trajectory_publisher_ = node.advertise<TrajectoryBatch>("trajectories", 4);
  // No Nagle delay: a request is a few bytes and starts seconds of work.
  policy_subscriber_ = node.subscribe("policy", 1, &RolloutRos::onPolicy, this,
                                      ros::TransportHints().tcpNoDelay());
  request_subscriber_ = node.subscribe("learner/sample_request", 1, &RolloutRos::onSampleRequest,
                                       this, ros::TransportHints().tcpNoDelay());
  rollout_service_ = private_node.advertiseService("rollout_from_state",
                                                   &RolloutRos::onRolloutFromState, this);
  sampling_thread_ = std::thread(&RolloutRos::samplingLoop, this);
}

RolloutRos::~RolloutRos() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  sampling_thread_.join();
}

void RolloutRos::checkPolicyFits(const PolicyFileContents& contents) const {
  if (contents.task != settings_.task) {
    throw std::invalid_argument("policy is for task '" + contents.task + "', this worker runs '" +
                                settings_.task + "'");
  }
  const PolicyArchitecture& a = contents.architecture;
  const int action_size = a.distribution == "categorical" ? environment_->numActions()
                                                          : environment_->actionSize();
  if (a.observation_size != environment_->observationSize() || a.action_size != action_size) {
    throw std::invalid_argument(
        "policy has observation_size " + std::to_string(a.observation_size) + " and action_size " +
        std::to_string(a.action_size) + "; task " + settings_.task + " needs " +
        std::to_string(environment_->observationSize()) + " and " + std::to_string(action_size));
  }
}

void RolloutRos::onPolicy(const PolicyParams::ConstPtr& msg) {
  std::shared_ptr<const PolicyFileContents> contents;
  try {
    contents = std::make_shared<const PolicyFileContents>(fromMsg(*msg));
    checkPolicyFits(*contents);
  } catch (const std::exception& error) {
    ROS_ERROR_STREAM_NAMED(kLog, worker_name_ << ": rejected policy version " << msg->version
                                              << ": " << error.what());
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    policy_ = contents;
    ++policy_serial_;
    answered_ = false;
  }
  ROS_DEBUG_STREAM_NAMED(kLog, worker_name_ << ": policy version " << msg->version);
  wake_.notify_all();
}

void RolloutRos::onSampleRequest(const SampleRequest::ConstPtr& msg) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // The batch in progress answers a copy of its request too (the learner sends a
    // request again when it hears nothing for a while, also while a long batch runs).
    if (sampling_ && sampling_key_ == keyOf(*msg, policy_serial_)) return;
    request_ = *msg;
    answered_ = false;
  }
  wake_.notify_all();
}

RolloutRos::RequestKey RolloutRos::keyOf(const SampleRequest& request,
                                         std::uint64_t policy_serial) {
  return RequestKey(policy_serial, request.run_id, request.policy_version, request.request_id);
}

void RolloutRos::samplingLoop() {
  std::unique_ptr<StochasticPolicy> policy;
  std::uint64_t policy_serial = 0;
  TrajectoryBatch msg;  // the last answer, sent again for a copy of its request
  bool have_answer = false;
  RequestKey answer_key;
  while (true) {
    SampleRequest request;
    std::shared_ptr<const PolicyFileContents> contents;
    std::uint64_t serial = 0;
    bool again = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      // Waits for a request of the policy version we hold, not yet answered.
      const auto ready = [&] {
        return stop_ || (!answered_ && !request_.mode.empty() && policy_ &&
                         policy_->policy_version == request_.policy_version);
      };
      while (!ready()) {
        wake_.wait_for(lock, std::chrono::milliseconds(200));
        if (!ros::ok()) stop_ = true;
      }
      if (stop_) return;
      request = request_;
      contents = policy_;
      serial = policy_serial_;
      answered_ = true;
      // The same request under the same policy message: its batch was lost or is late.
      again = have_answer && answer_key == keyOf(request, serial);
      sampling_ = !again;
      sampling_key_ = keyOf(request, serial);
    }
    try {
      if (!again) {
        have_answer = false;
        if (!policy || serial != policy_serial) {
          policy = std::make_unique<StochasticPolicy>(makePolicy(*contents));
          policy_serial = serial;
        }
        const auto start = std::chrono::steady_clock::now();
        const std::int64_t divergences = environment_->divergences();
        sampleBatch(request, policy.get(), &msg);
        if (environment_->divergences() > divergences) {
          ROS_WARN_STREAM_NAMED(
              kLog, worker_name_ << ": " << environment_->divergences() - divergences
                                 << " step(s) of request " << request.request_id
                                 << " diverged (MuJoCo found a bad number and reset the "
                                    "simulation): those episodes end there with reward 0; a "
                                    "model that blows up needs a smaller timestep or softer "
                                    "gains");
        }
        have_answer = true;
        answer_key = keyOf(request, serial);
        ROS_DEBUG_STREAM_NAMED(
            kLog, worker_name_ << ": version " << request.policy_version << " request "
                               << request.request_id << ": " << msg.simulator_steps
                               << " steps in "
                               << std::chrono::duration<double>(
                                      std::chrono::steady_clock::now() - start)
                                      .count()
                               << " s");
      } else {
        ROS_DEBUG_STREAM_NAMED(kLog, worker_name_ << ": version " << request.policy_version
                                                  << " request " << request.request_id
                                                  << " again: batch sent again");
      }
      waitForSubscriber();
      trajectory_publisher_.publish(msg);
    } catch (const std::exception& error) {
      ROS_ERROR_STREAM_NAMED(kLog, worker_name_ << ": cannot answer request "
                                                << request.request_id << " of version "
                                                << request.policy_version << ": " << error.what());
    }
    std::lock_guard<std::mutex> lock(mutex_);
    sampling_ = false;
  }
}

void RolloutRos::waitForSubscriber() const {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration<double>(kSubscriberWaitSeconds);
  while (trajectory_publisher_.getNumSubscribers() == 0 && ros::ok() &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void RolloutRos::sampleBatch(const SampleRequest& request, StochasticPolicy* policy,
                             TrajectoryBatch* msg) {
  // A rogue or mistyped request (4e9 steps) would hold the worker for hours or exhaust
  // its memory; the same bound as ~rollout_from_state refuses it up front.
  const std::uint64_t steps = requestedSteps(request);
  if (steps > static_cast<std::uint64_t>(settings_.max_rollout_steps)) {
    throw std::invalid_argument(
        request.mode + " request of " + std::to_string(steps) +
        (request.mode == "vine" ? " steps (trunks x trunk_length + q_values x rollout_length)"
                                : " steps") +
        " exceeds ~max_rollout_steps " + std::to_string(settings_.max_rollout_steps));
  }
  ExperienceBatch batch;
  batch.policy_version = request.policy_version;
  // One sampler for the node's life: its environment, its noise streams and the episode
  // in progress carry over from one batch to the next, whatever the batch sizes.
  if (request.mode == "single_path") {
    if (!single_path_) {
      vine_.reset();
      SinglePathSettings s;
      s.num_steps = static_cast<int>(request.steps);
      s.seed = static_cast<std::uint64_t>(settings_.seed);
      s.worker_id = static_cast<std::uint64_t>(settings_.worker_id);
      single_path_ = std::make_unique<SinglePathSampler>(environment_.get(), s);
    }
    single_path_->setNumSteps(static_cast<int>(request.steps));
    single_path_->sample(policy, &batch.paths);
  } else if (request.mode == "vine") {
    VineSettings s;
    s.num_trunks = static_cast<int>(request.vine_trunks);
    s.trunk_length = static_cast<int>(request.vine_trunk_length);
    s.q_values_per_batch = static_cast<int>(request.vine_q_values);
    s.actions_per_state = static_cast<int>(request.vine_actions_per_state);
    s.rollout_length = static_cast<int>(request.vine_rollout_length);
    s.gamma = request.vine_gamma;
    s.seed = static_cast<std::uint64_t>(settings_.seed);
    s.worker_id = static_cast<std::uint64_t>(settings_.worker_id);
    if (!vine_) {
      single_path_.reset();
      vine_ = std::make_unique<VineSampler>(environment_.get(), s);
    }
    vine_->setBatchSettings(s);
    vine_->sample(policy, &batch);
  } else {
    throw std::invalid_argument("unknown mode '" + request.mode + "' (single_path or vine)");
  }
  *msg = toMsg(batch, worker_name_, settings_.task);
  msg->request_id = request.request_id;
  msg->run_id = request.run_id;
}

bool RolloutRos::onRolloutFromState(RolloutFromState::Request& request,
                                    RolloutFromState::Response& response) {
  response.success = false;
  std::shared_ptr<const PolicyFileContents> contents;
  std::uint64_t serial = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    contents = policy_;
    serial = policy_serial_;
  }
  if (!contents) {
    response.message = "no policy received on " + policy_subscriber_.getTopic() + " yet";
    ROS_ERROR_STREAM_NAMED(kLog, worker_name_ << ": rollout_from_state: " << response.message);
    return true;
  }
  try {
    if (request.k < 1 || request.horizon < 1) {
      throw std::invalid_argument("k and horizon must be >= 1, got k " +
                                  std::to_string(request.k) + ", horizon " +
                                  std::to_string(request.horizon));
    }
    if (static_cast<std::uint64_t>(request.k) * request.horizon >
        static_cast<std::uint64_t>(settings_.max_rollout_steps)) {
      throw std::invalid_argument("k x horizon = " +
                                  std::to_string(static_cast<std::uint64_t>(request.k) *
                                                 request.horizon) +
                                  " steps exceeds ~max_rollout_steps " +
                                  std::to_string(settings_.max_rollout_steps));
    }
    const SimSnapshot state = fromMsg(request.state);
    if (!service_policy_ || serial != service_policy_serial_) {
      service_policy_ = std::make_unique<StochasticPolicy>(makePolicy(*contents));
      service_policy_serial_ = serial;
    }
    Eigen::MatrixXd actions;
    Eigen::VectorXd q;
    service_sampler_->rolloutFromState(state, static_cast<int>(request.k),
                                       static_cast<int>(request.horizon), request.seed,
                                       service_policy_.get(), &actions, &q);
    response.action_size = static_cast<std::uint32_t>(actions.rows());
    response.actions.assign(actions.data(), actions.data() + actions.size());
    response.q.assign(q.data(), q.data() + q.size());
    response.success = true;
    response.message = "policy version " + std::to_string(contents->policy_version) + ", " +
                       std::to_string(request.k) + " branches of " +
                       std::to_string(request.horizon) + " steps";
  } catch (const std::exception& error) {
    response.message = error.what();
    ROS_ERROR_STREAM_NAMED(kLog, worker_name_ << ": rollout_from_state rejected: " << error.what());
  }
  return true;
}

}  // namespace trpo_ros
