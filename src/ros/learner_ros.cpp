#include "trpo_ros/ros/learner_ros.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include <trpo_ros/PolicyParams.h>
#include <trpo_ros/SampleRequest.h>

#include "trpo_ros/ros/parameters.h"
#include "trpo_ros/ros/policy_conversions.h"

namespace trpo_ros {
namespace {

constexpr char kLog[] = "learner";

std::string join(const std::vector<int>& values) {
  std::ostringstream out;
  out << "[";
  for (std::size_t i = 0; i < values.size(); ++i) out << (i ? ", " : "") << values[i];
  out << "]";
  return out.str();
}

StepRule parseStepRule(const std::string& name) {
  if (name == "trpo") return StepRule::kTrpo;
  if (name == "natural_gradient") return StepRule::kNaturalGradientFixedStep;
  if (name == "empirical_fisher") return StepRule::kEmpiricalFisher;
  if (name == "max_kl") return StepRule::kMaxKl;
  throw std::invalid_argument("~trpo/step_rule '" + name +
                              "' is unknown: trpo, natural_gradient, empirical_fisher or max_kl");
}

template <typename T>
void readKnob(ParameterReader* p, const char* name, T* field) {
  p->read(name, field);
}
// trpo/step_rule is a name in the config (training_parameters.h).
void readKnob(ParameterReader* p, const char* name, StepRule* rule) {
  std::string text = "trpo";
  p->read(name, &text);
  *rule = parseStepRule(text);
}

SampleRequest toMsg(const BatchRequest& r) {
  SampleRequest msg;
  msg.policy_version = r.policy_version;
  msg.request_id = r.request_id;
  msg.run_id = r.run_id;
  msg.mode = r.mode;
  msg.steps = r.steps;
  msg.vine_trunks = r.vine_trunks;
  msg.vine_trunk_length = r.vine_trunk_length;
  msg.vine_q_values = r.vine_q_values;
  msg.vine_actions_per_state = r.vine_actions_per_state;
  msg.vine_rollout_length = r.vine_rollout_length;
  msg.vine_gamma = r.vine_gamma;
  return msg;
}

TrainingStats toStats(const LearnerIteration& iteration) {
  const IterationResult& r = iteration.result;
  TrainingStats s;
  s.iteration = static_cast<std::uint32_t>(r.iteration);
  s.policy_version = r.policy_version;
  s.env_steps = r.env_steps;
  s.episodes = static_cast<std::uint32_t>(r.episodes);
  s.mean_return = r.mean_return;
  s.kl = r.trpo.mean_kl;
  s.max_kl = r.trpo.max_kl;
  s.entropy = r.trpo.entropy;
  s.surrogate_before = r.trpo.surrogate_before;
  s.surrogate_after = r.trpo.surrogate_after;
  s.surrogate_improvement = r.trpo.actual_improvement;
  s.expected_improvement = r.trpo.expected_improvement;
  s.cg_iterations = static_cast<std::uint32_t>(r.trpo.cg_iterations);
  s.cg_residual = r.trpo.cg_residual;
  s.line_search_steps = static_cast<std::uint32_t>(r.trpo.line_search_steps);
  s.step_accepted = r.trpo.accepted;
  s.value_loss = r.value_loss;
  s.sampling_seconds = iteration.sampling_seconds;
  s.update_seconds = r.update_seconds;
  return s;
}

}  // namespace

LearnerSettings LearnerRos::readSettings(const ros::NodeHandle& private_node) {
  LearnerSettings s;
  ParameterReader p(private_node);
  p.read("task", &s.task);
  p.read("task_file", &s.task_file);
  p.read("task_directory", &s.task_directory);
  p.read("mode", &s.mode);
  p.read("seed", &s.seed);
  p.read("auto", &s.auto_train);
  p.read("output", &s.output);
  p.read("timeout", &s.timeout);
  p.read("workers", &s.workers);
  p.read("max_request_steps", &s.max_request_steps);
  p.read("resume", &s.resume);
  p.read("overlap_value_fit", &s.overlap_value_fit);
  p.read("max_failed_iterations", &s.max_failed_iterations);
  forEachTrainingParameter(&s, [&p](const char* name, auto* field) { readKnob(&p, name, field); });
  checkLearnerSettings(s);
  p.warnUnread();
  return s;
}

LearnerRos::LearnerRos(ros::NodeHandle node, ros::NodeHandle private_node) {
  const LearnerSettings settings = readSettings(private_node);
  policy_publisher_ = node.advertise<PolicyParams>("policy", 1, true);
  request_publisher_ = private_node.advertise<SampleRequest>("sample_request", 1, true);
  stats_publisher_ = private_node.advertise<TrainingStats>("stats", 100);
  ros::NodeHandle trajectory_node(node);
  trajectory_node.setCallbackQueue(&trajectory_queue_);

  LearnerHooks hooks;
  hooks.publish_policy = [this](const PolicyFileContents& c) { policy_publisher_.publish(toMsg(c)); };
  hooks.publish_request = [this](const BatchRequest& r) { request_publisher_.publish(toMsg(r)); };
  hooks.registered_workers = [this] { return trajectory_subscriber_.getNumPublishers(); };
  hooks.running = [] { return ros::ok(); };
  hooks.info = [](const std::string& m) { ROS_INFO_STREAM_NAMED(kLog, "learner: " << m); };
  hooks.warn = [](const std::string& m) { ROS_WARN_STREAM_NAMED(kLog, "learner: " << m); };
  hooks.debug = [](const std::string& m) { ROS_DEBUG_STREAM_NAMED(kLog, "learner: " << m); };
  hooks.topic = trajectory_node.resolveName("trajectories");
  learner_ = std::make_unique<Learner>(settings, std::move(hooks));
  const Learner& learner = *learner_;
  const StochasticPolicy policy = learner.policy();
  shape_.observation_size = policy.observationSize();
  shape_.action_size = policy.actionSize();
  shape_.distribution_size = policy.distributionSize();
  logSettings();

  // Unbounded queue: what arrives is bounded by the learner's own requests, and a batch
  // dropped by a full queue would cost a straggler wait.
  trajectory_subscriber_ = trajectory_node.subscribe(
      "trajectories", 0, &LearnerRos::onTrajectories, this, ros::TransportHints().tcpNoDelay());
  trajectory_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &trajectory_queue_);
  trajectory_spinner_->start();

  update_service_ = private_node.advertiseService("update", &LearnerRos::onUpdate, this);
  save_policy_service_ =
      private_node.advertiseService("save_policy", &LearnerRos::onSavePolicy, this);
  diagnostics_ = std::make_unique<LearnerDiagnostics>(
      node, private_node, [this] { return trajectory_subscriber_.getNumPublishers(); },
      learner.settings().max_failed_iterations);
  diagnostics_->start(learner.iteration(), learner.policyVersion(), learner.envSteps());
  train_action_ = std::make_unique<TrainActionServer>(
      private_node, "train",
      [this](bool another, TrainingStats* stats, std::string* error) {
        return iterate(another, stats, error);
      },
      learner.policyPath(), learner.checkpointPath());
  if (learner.settings().auto_train) auto_thread_ = std::thread(&LearnerRos::autoTrain, this);
}

LearnerRos::~LearnerRos() {
  stopping_ = true;
  learner_->stop();
  train_action_.reset();  // its running goal stops after the current iteration
  if (auto_thread_.joinable()) auto_thread_.join();
  trajectory_spinner_->stop();
  diagnostics_.reset();
}

void LearnerRos::logSettings() const {
  const LearnerSettings& s = learner_->settings();
  const PolicyArchitecture& architecture = learner_->architecture();
  ROS_INFO_STREAM_NAMED(
      kLog, "learner: task " << s.task << " (" << architecture.distribution << ", "
                             << architecture.observation_size << " observations, "
                             << architecture.action_size << " actions), mode " << s.mode
                             << ", seed " << s.seed << ", auto " << s.auto_train
                             << ", iterations " << s.iterations << ", workers "
                             << s.workers << ", output '"
                             << s.output << "', timeout " << s.timeout << " s");
  ROS_INFO_STREAM_NAMED(
      kLog, "learner: policy hidden_sizes "
                << join(s.policy.hidden_sizes) << " (" << learner_->numPolicyParameters()
                << " parameters), initial_log_std " << s.policy.initial_log_std
                << ", observation_clip " << s.policy.observation_clip);
  if (s.mode == "single_path") {
    ROS_INFO_STREAM_NAMED(kLog, "learner: batch_steps " << s.batch_steps
                                                        << ", max_request_steps "
                                                        << s.max_request_steps);
  } else {
    ROS_INFO_STREAM_NAMED(
        kLog, "learner: vine trunks " << s.vine.num_trunks << " x "
                                      << s.vine.trunk_length << " steps, q_values "
                                      << s.vine.q_values_per_batch << ", actions_per_state "
                                      << s.vine.actions_per_state << ", rollout_length "
                                      << s.vine.rollout_length);
  }
  const TrainerSettings& t = s.trainer;
  ROS_INFO_STREAM_NAMED(
      kLog, "learner: gamma " << t.gamma << ", gae_lambda " << t.gae_lambda << ", max_kl "
                              << t.trpo.max_kl << ", cg_iterations " << t.trpo.cg_iterations
                              << ", damping " << t.trpo.damping << ", fvp_subsample "
                              << t.trpo.fvp_subsample << ", fvp_threads " << t.trpo.fvp_threads
                              << ", backtrack_ratio "
                              << t.trpo.backtrack_ratio << ", max_backtracks "
                              << t.trpo.max_backtracks << ", standardize_advantages "
                              << t.standardize_advantages << ", normalize_observations "
                              << t.normalize_observations << ", normalize_as_sampled "
                              << t.normalize_as_sampled << ", reward_normalization "
                              << t.reward_normalization.enabled << ", orthogonal_init "
                              << t.orthogonal_init << ", value_function hidden_sizes "
                              << join(t.value_function.hidden_sizes) << ", epochs "
                              << t.value_function.epochs);

}

ExperienceBatch LearnerRos::convert(const TrajectoryBatch& msg) const {
  const LearnerSettings& settings = learner_->settings();
  if (msg.task != settings.task) {
    throw std::invalid_argument("task is '" + msg.task + "', the learner trains '" +
                                settings.task + "'");
  }
  checkShape(msg, shape_);
  const bool vine = settings.mode == "vine";
  if (vine && (msg.vine_states == 0 ||
               msg.vine_actions_per_state !=
                   static_cast<std::uint32_t>(settings.vine.actions_per_state))) {
    throw std::invalid_argument("mode vine needs vine states with " +
                                std::to_string(settings.vine.actions_per_state) +
                                " actions each");
  }
  if (!vine && (msg.vine_states != 0 || msg.num_steps == 0)) {
    throw std::invalid_argument("mode single_path needs steps and no vine data");
  }
  return fromMsg(msg);
}

void LearnerRos::onTrajectories(const TrajectoryBatch::ConstPtr& msg) {
  // Nothing may escape a subscriber callback (it would end the spinner thread).
  try {
    BatchAnswer answer;
    answer.run_id = msg->run_id;
    answer.policy_version = msg->policy_version;
    answer.request_id = msg->request_id;
    answer.worker = msg->worker;
    answer.amount = learner_->settings().mode == "single_path"
                        ? msg->num_steps
                        : static_cast<std::uint64_t>(msg->vine_states) * msg->vine_actions_per_state;
    std::string why;
    const BatchCollector::Receipt receipt =
        learner_->collector().receive(answer, [&] { return convert(*msg); }, &why);
    if (receipt == BatchCollector::Receipt::kRejected) {
      ROS_ERROR_STREAM_THROTTLE_NAMED(5.0, kLog, "learner: rejected a batch of " << msg->worker
                                                                              << ": " << why);
    } else if (receipt == BatchCollector::Receipt::kDropped) {
      ROS_DEBUG_STREAM_NAMED(kLog, "learner: dropped a batch of " << msg->worker << ": " << why);
    }
  } catch (const std::exception& e) {
    ROS_ERROR_STREAM_THROTTLE_NAMED(5.0, kLog, "learner: a batch of " << msg->worker
                                                                  << " failed: " << e.what());
  }
}

bool LearnerRos::runIteration(bool another, TrainingStats* stats, std::string* error) {
  LearnerIteration iteration;
  if (!learner_->runIteration(another, &iteration, error)) return false;
  *stats = toStats(iteration);
  stats_publisher_.publish(*stats);
  ROS_INFO_STREAM_NAMED(kLog, "learner: iteration " << stats->iteration << ": return "
                                                    << stats->mean_return << " ("
                                                    << stats->episodes << " episodes), kl "
                                                    << stats->kl << ", entropy "
                                                    << stats->entropy << ", "
                                                    << (stats->step_accepted ? "accepted"
                                                                             : "rejected")
                                                    << ", " << stats->env_steps
                                                    << " steps, sampling "
                                                    << stats->sampling_seconds << " s, update "
                                                    << stats->update_seconds << " s");
  return true;
}

bool LearnerRos::onUpdate(Update::Request& request, Update::Response& response) {
  // Nothing may escape a service callback: roscpp would answer with a bare error.
  try {
    return update(request, response);
  } catch (const std::exception& e) {
    response.success = false;
    response.message = std::string("update failed: ") + e.what();
    ROS_ERROR_STREAM_NAMED(kLog, "learner: " << response.message);
    return true;
  }
}

bool LearnerRos::update(const Update::Request& request, Update::Response& response) {
  const std::uint32_t iterations = std::max<std::uint32_t>(1, request.iterations);
  response.success = true;
  for (std::uint32_t i = 0; i < iterations; ++i) {
    TrainingStats stats;
    std::string error;
    if (!iterate(i + 1 < iterations, &stats, &error)) {
      response.success = false;
      response.message = "iteration " + std::to_string(i + 1) + " of " +
                         std::to_string(iterations) + " failed: " + error;
      ROS_ERROR_STREAM_NAMED(kLog, "learner: update: " << response.message);
      return true;
    }
    response.stats.push_back(stats);
  }
  const TrainingStats& last = response.stats.back();
  std::ostringstream message;
  message << iterations << " iteration" << (iterations > 1 ? "s" : "") << " done: policy version "
          << last.policy_version << ", mean return " << last.mean_return << ", "
          << last.env_steps << " environment steps";
  response.message = message.str();
  return true;
}

bool LearnerRos::onSavePolicy(SavePolicy::Request& request, SavePolicy::Response& response) {
  response.success = false;
  if (request.path.empty()) {
    response.message = "path is empty";
    return true;
  }
  const PolicyFileContents contents = learner_->publishedPolicy();
  try {
    savePolicyFile(request.path, contents);
    response.success = true;
    response.message = "saved policy version " + std::to_string(contents.policy_version) +
                       " to " + request.path;
  } catch (const std::exception& error) {
    response.message = error.what();
    ROS_ERROR_STREAM_NAMED(kLog, "learner: save_policy: " << error.what());
  }
  return true;
}

void LearnerRos::autoTrain() {
  const auto iterations = static_cast<std::uint64_t>(learner_->settings().iterations);
  const int max_failed = learner_->settings().max_failed_iterations;
  while (ros::ok()) {
    if (stopping_) return;
    const std::uint64_t done = learner_->iteration();
    if (done >= iterations) {
      ROS_INFO_STREAM_NAMED(kLog, "learner: trained " << done << " iterations; policy in '"
                                                      << learner_->policyPath() << "'; shutting down");
      ros::requestShutdown();
      return;
    }
    TrainingStats stats;
    std::string error;
    if (iterate(done + 1 < iterations, &stats, &error)) {
      continue;
    }
    int failures = 0;
    {
      std::lock_guard<std::mutex> lock(failures_mutex_);
      failures = consecutive_failures_;
    }
    if (failures < max_failed) {
      ROS_ERROR_STREAM_NAMED(kLog, "learner: " << error << "; retrying (failed iteration "
                                               << failures << " of at most "
                                               << max_failed
                                               << " in a row, ~max_failed_iterations)");
      continue;
    }
    std::ostringstream why;
    why << failures << " consecutive iterations failed (~max_failed_iterations "
        << max_failed << "); the last: " << error;
    ROS_FATAL_STREAM_NAMED(kLog, "learner: giving up training: " << why.str());
    gave_up_ = true;
    diagnostics_->gaveUp(why.str());
    // roscpp sends published messages from its network thread, which shutdown stops:
    // leave it a moment to deliver the ERROR status and the log line above.
    ros::WallDuration(1.0).sleep();
    ros::requestShutdown();
    return;
  }
}

bool LearnerRos::iterate(bool another, TrainingStats* stats, std::string* error) {
  bool ok = false;
  try {
    ok = runIteration(another, stats, error);
  } catch (const std::exception& e) {  // nothing may escape the training thread
    *error = e.what();
  }
  const std::uint64_t workers = learner_->lastWorkers();
  int failures = 0;
  {
    std::lock_guard<std::mutex> lock(failures_mutex_);
    consecutive_failures_ = ok ? 0 : consecutive_failures_ + 1;
    failures = consecutive_failures_;
  }
  if (ok) {
    diagnostics_->iterationDone(*stats, workers);
  } else {
    diagnostics_->iterationFailed(*error, failures);
  }
  return ok;
}

}  // namespace trpo_ros
