#include "trpo_ros/ros/learner_ros.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>

#include "trpo_ros/core/experience_screen.h"
#include "trpo_ros/core/iteration_outputs.h"
#include "trpo_ros/ros/parameters.h"
#include "trpo_ros/ros/policy_conversions.h"
#include "trpo_ros/sim/deployable_policy.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/experience_bounds.h"

namespace trpo_ros {
namespace {

constexpr char kLog[] = "learner";

// Seconds without any batch after which the current request is published again.
constexpr double kResendSeconds = 2.0;

// progress.csv columns, in order (learner_ros.h says what each is).
constexpr char kProgressHeader[] =
    "iteration,policy_version,env_steps,episodes,wall_seconds,mean_return,kl,max_kl,entropy,"
    "surrogate_before,surrogate_after,surrogate_improvement,expected_improvement,cg_iterations,"
    "cg_residual,line_search_steps,step_accepted,value_loss,sampling_seconds,update_seconds";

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

void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument(message);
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

// What a checkpoint must have been trained with to be resumed without ~resume: the task
// (and its file, if one was given), the mode, the seed and every training parameter of the config but the budget
// (total_steps, iterations: resuming to train longer is what a resume is for).
std::vector<std::pair<std::string, std::string>> runSettings(LearnerSettings s) {
  std::vector<std::pair<std::string, std::string>> run = {
      {"task", s.task}, {"task_file", s.task_file}, {"mode", s.mode},
      {"seed", std::to_string(s.seed)}};
  forEachTrainingParameter(&s, [&run](const char* name, auto* field) {
    const std::string key = name;
    if (key != "total_steps" && key != "iterations") run.emplace_back(key, settingText(*field));
  });
  return run;
}

// settings.yaml: one "key: value" line per run setting.
std::map<std::string, std::string> readRunSettings(const std::string& path) {
  std::map<std::string, std::string> run;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t colon = line.find(": ");
    if (line.empty() || line[0] == '#' || colon == std::string::npos) continue;
    run[line.substr(0, colon)] = line.substr(colon + 2);
  }
  return run;
}

void writeRunSettings(const std::string& path,
                      const std::vector<std::pair<std::string, std::string>>& run) {
  std::string text =
      "# Settings of the run that wrote checkpoint.bin (learner_node); a resume with other\n"
      "# settings is refused unless ~resume is true (./trpo train --resume, resume:=true).\n";
  for (const auto& [key, value] : run) text += key + ": " + value + "\n";
  writeFileAtomically(path, std::vector<std::uint8_t>(text.begin(), text.end()));
}

std::uint64_t ceilDiv(std::uint64_t a, std::uint64_t b) { return (a + b - 1) / b; }

// "%.17g" keeps every double exact in the CSV.
std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

std::string progressRow(const TrainingStats& s, double wall_seconds) {
  std::ostringstream row;
  row << s.iteration << ',' << s.policy_version << ',' << s.env_steps << ',' << s.episodes << ','
      << number(wall_seconds) << ',' << number(s.mean_return) << ',' << number(s.kl) << ','
      << number(s.max_kl) << ',' << number(s.entropy) << ',' << number(s.surrogate_before) << ','
      << number(s.surrogate_after) << ',' << number(s.surrogate_improvement) << ','
      << number(s.expected_improvement) << ',' << s.cg_iterations << ','
      << number(s.cg_residual) << ',' << s.line_search_steps << ',' << (s.step_accepted ? 1 : 0)
      << ',' << number(s.value_loss) << ',' << number(s.sampling_seconds) << ','
      << number(s.update_seconds) << '\n';
  return row.str();
}

// A new id per learner start: batches a stale worker of an earlier run still sends for
// the same version and request are told apart by it (it is not authentication).
std::string newRunId() {
  std::random_device device;
  std::mt19937_64 engine((static_cast<std::uint64_t>(device()) << 32) ^ device() ^
                         static_cast<std::uint64_t>(::getpid()) ^
                         static_cast<std::uint64_t>(ros::WallTime::now().toNSec()));
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(engine()));
  return text;
}

TrainingStats toStats(const IterationResult& r, double sampling_seconds) {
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
  s.sampling_seconds = sampling_seconds;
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
  forEachTrainingParameter(&s, [&p](const char* name, auto* field) { readKnob(&p, name, field); });

  require(s.mode == "single_path" || s.mode == "vine",
          "~mode must be single_path or vine, got '" + s.mode + "'");
  require(s.seed >= 0, "~seed must be >= 0");
  require(s.iterations >= 0, "~iterations must be >= 0 (0: from ~total_steps)");
  require(std::isfinite(s.total_steps) && s.total_steps > 0.0, "~total_steps must be > 0");
  require(std::isfinite(s.timeout) && s.timeout > 0.0, "~timeout must be > 0 seconds");
  require(s.workers >= 0, "~workers must be >= 0 (0: those registered)");
  require(s.batch_steps >= 1, "~batch_steps must be >= 1");
  require(s.max_request_steps >= 1, "~max_request_steps must be >= 1");
  p.read("max_failed_iterations", &s.max_failed_iterations);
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
  p.warnUnread();
  return s;
}

LearnerRos::LearnerRos(ros::NodeHandle node, ros::NodeHandle private_node)
    : settings_(readSettings(private_node)), start_time_(ros::WallTime::now()) {
  EnvironmentSettings environment_settings;
  environment_settings.task = settings_.task;
  environment_settings.task_file = settings_.task_file;
  environment_settings.task_directory = settings_.task_directory;
  environment_ = std::make_unique<const Environment>(environment_settings);
  const Environment& environment = *environment_;
  settings_.task = environment.task().name;  // a task file names its own task
  bounds_ = experienceBounds(environment, settings_.vine.rollout_length);
  run_id_ = newRunId();

  PolicyArchitecture architecture = settings_.policy;
  architecture.distribution = environment.isDiscrete() ? "categorical" : "gaussian";
  architecture.observation_size = environment.observationSize();
  architecture.action_size =
      environment.isDiscrete() ? environment.numActions() : environment.actionSize();
  if (settings_.mode == "vine" && environment.isDiscrete()) {
    require(settings_.vine.actions_per_state == environment.numActions(),
            "~vine/actions_per_state must equal the " + std::to_string(environment.numActions()) +
                " actions of task " + settings_.task + " (eq. 15: one branch per action)");
  }
  trainer_ = std::make_unique<Trainer>(architecture, settings_.trainer,
                                       static_cast<std::uint64_t>(settings_.seed));
  shape_.observation_size = trainer_->policy().observationSize();
  shape_.action_size = trainer_->policy().actionSize();
  shape_.distribution_size = trainer_->policy().distributionSize();

  if (settings_.iterations == 0) {
    const double per_iteration =
        settings_.mode == "single_path"
            ? settings_.batch_steps
            : static_cast<double>(settings_.vine.num_trunks) * settings_.vine.trunk_length +
                  static_cast<double>(settings_.vine.q_values_per_batch) *
                      settings_.vine.rollout_length;
    settings_.iterations = static_cast<int>(std::ceil(settings_.total_steps / per_iteration));
  }

  ROS_INFO_STREAM_NAMED(
      kLog, "learner: task " << settings_.task << " (" << architecture.distribution << ", "
                             << architecture.observation_size << " observations, "
                             << architecture.action_size << " actions), mode " << settings_.mode
                             << ", seed " << settings_.seed << ", auto " << settings_.auto_train
                             << ", iterations " << settings_.iterations << ", workers "
                             << settings_.workers << ", output '"
                             << settings_.output << "', timeout " << settings_.timeout << " s");
  ROS_INFO_STREAM_NAMED(
      kLog, "learner: policy hidden_sizes "
                << join(settings_.policy.hidden_sizes) << " (" << trainer_->policy().numParameters()
                << " parameters), initial_log_std " << settings_.policy.initial_log_std
                << ", observation_clip " << settings_.policy.observation_clip);
  if (settings_.mode == "single_path") {
    ROS_INFO_STREAM_NAMED(kLog, "learner: batch_steps " << settings_.batch_steps
                                                        << ", max_request_steps "
                                                        << settings_.max_request_steps);
  } else {
    ROS_INFO_STREAM_NAMED(
        kLog, "learner: vine trunks " << settings_.vine.num_trunks << " x "
                                      << settings_.vine.trunk_length << " steps, q_values "
                                      << settings_.vine.q_values_per_batch << ", actions_per_state "
                                      << settings_.vine.actions_per_state << ", rollout_length "
                                      << settings_.vine.rollout_length);
  }
  const TrainerSettings& t = settings_.trainer;
  ROS_INFO_STREAM_NAMED(
      kLog, "learner: gamma " << t.gamma << ", gae_lambda " << t.gae_lambda << ", max_kl "
                              << t.trpo.max_kl << ", cg_iterations " << t.trpo.cg_iterations
                              << ", damping " << t.trpo.damping << ", fvp_subsample "
                              << t.trpo.fvp_subsample << ", fvp_threads " << t.trpo.fvp_threads
                              << ", backtrack_ratio "
                              << t.trpo.backtrack_ratio << ", max_backtracks "
                              << t.trpo.max_backtracks << ", standardize_advantages "
                              << t.standardize_advantages << ", normalize_observations "
                              << t.normalize_observations << ", value_function hidden_sizes "
                              << join(t.value_function.hidden_sizes) << ", epochs "
                              << t.value_function.epochs);

  resumeOrStart();

  policy_publisher_ = node.advertise<PolicyParams>("policy", 1, true);
  request_publisher_ = private_node.advertise<SampleRequest>("sample_request", 1, true);
  stats_publisher_ = private_node.advertise<TrainingStats>("stats", 100);
  publishIdle();
  publishPolicy(currentPolicy());

  ros::NodeHandle trajectory_node(node);
  trajectory_node.setCallbackQueue(&trajectory_queue_);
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
      settings_.max_failed_iterations);
  diagnostics_->start(trainer_->iteration(), trainer_->policyVersion(), trainer_->envSteps());
  train_action_ = std::make_unique<TrainActionServer>(
      private_node, "train",
      [this](bool another, TrainingStats* stats, std::string* error) {
        return iterate(another, stats, error);
      },
      policy_path_, checkpoint_path_);
  if (settings_.auto_train) auto_thread_ = std::thread(&LearnerRos::autoTrain, this);
}

LearnerRos::~LearnerRos() {
  {
    std::lock_guard<std::mutex> lock(data_mutex_);
    stopping_ = true;
  }
  data_arrived_.notify_all();
  train_action_.reset();  // its running goal stops after the current iteration
  if (auto_thread_.joinable()) auto_thread_.join();
  trajectory_spinner_->stop();
  diagnostics_.reset();
}

void LearnerRos::resumeOrStart() {
  if (settings_.output.empty()) {
    ROS_WARN_STREAM_NAMED(kLog, "learner: ~output is empty: no progress.csv, policy file or "
                                "checkpoint will be written (use ~save_policy)");
    return;
  }
  std::filesystem::create_directories(settings_.output);
  const std::filesystem::path folder(settings_.output);
  progress_path_ = (folder / "progress.csv").string();
  checkpoint_path_ = (folder / "checkpoint.bin").string();
  policy_path_ = (folder / "policy.trpo").string();
  const std::string settings_path = (folder / "settings.yaml").string();
  // A write killed half-way leaves its temporary file (writeFileAtomically writes
  // NAME.tmp.XXXXXX, then renames it); the file it was to replace is intact.
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    for (const char* file : {"progress.csv", "checkpoint.bin", "policy.trpo", "settings.yaml"}) {
      if (name.rfind(std::string(file) + ".tmp.", 0) == 0) std::filesystem::remove(entry.path());
    }
  }

  const auto run = runSettings(settings_);
  if (std::filesystem::exists(checkpoint_path_)) {
    if (!std::filesystem::exists(settings_path)) {
      ROS_WARN_STREAM_NAMED(kLog, "learner: " << settings_path << " is missing: cannot check "
                                              "that " << checkpoint_path_
                                              << " was made with these settings");
    } else {
      const std::map<std::string, std::string> recorded = readRunSettings(settings_path);
      // A knob newer than the run's settings.yaml, at its default, is no difference.
      const auto defaults = runSettings(LearnerSettings());
      std::string differences;
      for (const auto& [key, value] : run) {
        const auto it = recorded.find(key);
        if (it == recorded.end() &&
            std::find(defaults.begin(), defaults.end(), std::make_pair(key, value)) !=
                defaults.end()) {
          continue;
        }
        const std::string before = it == recorded.end() ? "(not recorded)" : it->second;
        if (before != value) {
          differences += (differences.empty() ? "" : ", ") + key + " " + before + " (now " +
                         value + ")";
        }
      }
      if (!differences.empty() && !settings_.resume) {
        throw std::invalid_argument(
            checkpoint_path_ + " was made with other settings: " + differences +
            "; refusing to resume it. Set ~resume true (./trpo train --resume, resume:=true) "
            "to continue it with these settings, or choose another ~output");
      }
      if (!differences.empty()) {
        ROS_WARN_STREAM_NAMED(kLog, "learner: ~resume is true: continuing " << checkpoint_path_
                                        << " with other settings: " << differences);
      }
    }
    trainer_->loadCheckpoint(checkpoint_path_);
    ROS_INFO_STREAM_NAMED(kLog, "learner: resumed from " << checkpoint_path_ << " at iteration "
                                                         << trainer_->iteration()
                                                         << ", policy version "
                                                         << trainer_->policyVersion() << ", "
                                                         << trainer_->envSteps()
                                                         << " environment steps");
  }
  // Rows after the checkpoint's iteration (written just before a crash) are redone.
  std::ifstream in(progress_path_);
  if (in) {
    std::string line, kept;
    bool header = true, changed = false;
    while (std::getline(in, line)) {
      if (header) {
        kept += line + "\n";
        header = false;
        continue;
      }
      if (in.eof()) {  // a last line without its newline was cut by a crash
        changed = true;
        break;
      }
      const std::uint64_t iteration = std::strtoull(line.c_str(), nullptr, 10);
      if (iteration == 0 || iteration > trainer_->iteration()) {
        changed = true;
        continue;
      }
      kept += line + "\n";
      std::istringstream fields(line);
      std::string field;
      for (int column = 0; column < 5 && std::getline(fields, field, ','); ++column) {
        if (column == 4) wall_offset_ = std::strtod(field.c_str(), nullptr);
      }
    }
    in.close();
    if (changed) {
      writeFileAtomically(progress_path_, std::vector<std::uint8_t>(kept.begin(), kept.end()));
      ROS_INFO_STREAM_NAMED(kLog, "learner: cut " << progress_path_ << " back to iteration "
                                                  << trainer_->iteration());
    }
  }
  if (trainer_->iteration() > 0) savePolicyFile(policy_path_, currentPolicy());
  writeRunSettings(settings_path, run);
}

PolicyFileContents LearnerRos::currentPolicy() const { return policyOf(*trainer_); }

PolicyFileContents LearnerRos::policyOf(const Trainer& trainer) const {
  return deployablePolicy(*environment_, trainer.policy(), trainer.policyVersion());
}

void LearnerRos::publishPolicy(PolicyFileContents contents) {
  policy_publisher_.publish(toMsg(contents));
  std::lock_guard<std::mutex> lock(policy_mutex_);
  policy_ = std::move(contents);
}

void LearnerRos::writeOutputs(const Trainer& next, const TrainingStats& stats,
                              const std::vector<std::uint8_t>& policy_bytes) {
  if (settings_.output.empty()) return;
  const double wall = wall_offset_ + (ros::WallTime::now() - start_time_).toSec();
  // The policy file is renamed first, the checkpoint last: the checkpoint is what a
  // resume trusts (it cuts progress.csv back to it and rewrites the policy file from it).
  OutputFile policy{policy_path_, policy_bytes, std::nullopt};
  if (std::filesystem::is_regular_file(policy_path_)) {
    policy.previous = readFileBytes(policy_path_, std::numeric_limits<std::size_t>::max());
  }
  writeIterationOutputs(progress_path_, kProgressHeader, progressRow(stats, wall),
                        {policy, OutputFile{checkpoint_path_, next.checkpointBytes(), std::nullopt}});
}

bool LearnerRos::commitIteration(const std::vector<ExperienceBatch>& batches,
                                 double sampling_seconds, bool another, TrainingStats* stats,
                                 std::string* error) {
  // All or nothing: the update runs on a copy of the trainer, the new policy is checked
  // as a policy file, and the outputs are written; only then does the copy replace the
  // trainer. Any failure leaves the trainer and the files as they were, and /policy
  // shows the trainer's policy again, so the next iteration starts from the same state.
  //
  // With ~overlap_value_fit (and another iteration to follow), the new policy is
  // published and the next batch requested right after the policy step, and the value
  // function is fitted while the workers sample: the fit only changes the next
  // iteration's advantages, so the trainer's computation and every file are the same
  // bytes as without the overlap. The files are still written once per iteration,
  // after the fit: checkpoint.bin, policy.trpo and progress.csv always hold a completed
  // iteration. The published policy runs one version ahead of them for the length of
  // the fit; a learner killed then resumes from the previous iteration and samples that
  // version anew (a new run id, so nothing sampled for the lost one is used); a fit or
  // write that fails publishes the trainer's policy again and drops the early request.
  auto next = std::make_unique<Trainer>(*trainer_);
  const auto failed = [&](const std::exception& e) {
    *error = "the update of policy version " + std::to_string(trainer_->policyVersion()) +
             " on the batches of " + senders_ + " failed, nothing changed: " + e.what();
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
    std::lock_guard<std::mutex> lock(data_mutex_);
    beginGatherLocked(*next);
    prefetched_ = true;
  }
  try {
    next->fitValueFunction(&result);
    *stats = toStats(result, sampling_seconds);
    writeOutputs(*next, *stats, policy_bytes);
  } catch (const std::exception& e) {
    if (early) {
      {
        std::lock_guard<std::mutex> lock(data_mutex_);
        collecting_ = false;
        prefetched_ = false;
        batches_.clear();
      }
      publishIdle();
      publishPolicy(currentPolicy());
    }
    return failed(e);
  }
  trainer_ = std::move(next);
  if (!early) publishPolicy(contents);
  stats_publisher_.publish(*stats);
  return true;
}

std::uint64_t LearnerRos::batchAmount() const {
  return settings_.mode == "single_path"
             ? static_cast<std::uint64_t>(settings_.batch_steps)
             : static_cast<std::uint64_t>(settings_.vine.q_values_per_batch);
}

std::uint64_t LearnerRos::amountOf(const TrajectoryBatch& msg) const {
  return settings_.mode == "single_path"
             ? msg.num_steps
             : static_cast<std::uint64_t>(msg.vine_states) * msg.vine_actions_per_state;
}

void LearnerRos::requestLocked(std::uint32_t request_id, std::uint64_t amount,
                               std::uint64_t workers) {
  SampleRequest request;
  request.policy_version = collect_version_;
  request.request_id = request_id;
  request.run_id = run_id_;
  request.mode = settings_.mode;
  if (settings_.mode == "single_path") {
    request.steps = static_cast<std::uint32_t>(
        std::min<std::uint64_t>(settings_.max_request_steps, ceilDiv(amount, workers)));
  } else {
    const std::uint64_t k = settings_.vine.actions_per_state;
    const std::uint64_t q = ceilDiv(ceilDiv(amount, workers), k) * k;
    std::uint64_t trunks = std::max<std::uint64_t>(
        1, ceilDiv(static_cast<std::uint64_t>(settings_.vine.num_trunks) * q,
                   settings_.vine.q_values_per_batch));
    trunks = std::max(trunks, ceilDiv(q / k, settings_.vine.trunk_length));
    request.vine_trunks = static_cast<std::uint32_t>(trunks);
    request.vine_trunk_length = static_cast<std::uint32_t>(settings_.vine.trunk_length);
    request.vine_q_values = static_cast<std::uint32_t>(q);
    request.vine_actions_per_state = static_cast<std::uint32_t>(k);
    request.vine_rollout_length = static_cast<std::uint32_t>(settings_.vine.rollout_length);
    request.vine_gamma = settings_.trainer.gamma;
  }
  request_id_ = request_id;
  request_ = request;
  request_time_ = ros::WallTime::now();
  sent_time_ = request_time_;
  expected_answers_ = workers;
  answers_this_request_ = 0;
  first_answer_seconds_ = 0.0;
  ++sends_;
  request_publisher_.publish(request_);
  ROS_DEBUG_STREAM_NAMED(kLog, "learner: version " << collect_version_ << " request "
                                                   << request_id << " to " << workers
                                                   << " workers for " << amount);
}

void LearnerRos::resendLocked() {
  sent_time_ = ros::WallTime::now();
  ++sends_;
  ++resends_;
  request_publisher_.publish(request_);
  ROS_DEBUG_STREAM_NAMED(kLog, "learner: version " << collect_version_ << " request "
                                                   << request_id_ << " sent again");
}

void LearnerRos::publishIdle() {
  SampleRequest idle;
  idle.policy_version = trainer_->policyVersion();
  idle.run_id = run_id_;
  request_publisher_.publish(idle);
}

void LearnerRos::beginGatherLocked(const Trainer& trainer) {
  collecting_ = true;
  prefetched_ = false;
  collect_version_ = trainer.policyVersion();
  screen_policy_ = std::make_shared<const StochasticPolicy>(trainer.policy());
  rejected_ = 0;
  last_rejection_.clear();
  collected_ = 0;
  batches_.clear();
  answered_.clear();
  responders_.clear();
  dropped_ = 0;
  sends_ = 0;
  resends_ = 0;
  gather_start_ = ros::WallTime::now();
  last_batch_time_ = gather_start_;
  // The master keeps listing a worker that was killed, so the registered publishers
  // may overcount; the workers that answered last time are the better estimate.
  const std::uint64_t publishers = std::max(1U, trajectory_subscriber_.getNumPublishers());
  std::uint64_t workers = publishers;
  if (last_workers_ > 0) {
    workers = std::min(last_workers_, publishers);
  } else if (settings_.workers > 0) {
    workers = static_cast<std::uint64_t>(settings_.workers);
  }
  requestLocked(1, batchAmount(), workers);
}

bool LearnerRos::gather(std::vector<ExperienceBatch>* batches, double* seconds,
                        std::string* error) {
  const std::uint64_t needed = batchAmount();
  const char* unit = settings_.mode == "single_path" ? "environment steps" : "Q-values";
  bool ok = false;
  ros::WallTime start;
  {
    std::unique_lock<std::mutex> lock(data_mutex_);
    if (prefetched_ && collecting_ && collect_version_ == trainer_->policyVersion()) {
      // Requested by commitIteration before the last value fit: the answers so far
      // count; the ~timeout silence is counted from now, when the learner waits.
      prefetched_ = false;
      last_batch_time_ = std::max(last_batch_time_, ros::WallTime::now());
    } else {
      beginGatherLocked(*trainer_);
    }
    start = gather_start_;
    while (true) {
      if (collected_ >= needed) {
        ok = true;
        break;
      }
      if (stopping_ || !ros::ok()) {
        *error = "the learner is shutting down";
        break;
      }
      const ros::WallTime now = ros::WallTime::now();
      if ((now - last_batch_time_).toSec() >= settings_.timeout) {
        std::ostringstream message;
        message << "no experience arrived for policy version " << collect_version_ << " within "
                << settings_.timeout << " s (~timeout): got " << collected_ << " of " << needed
                << " " << unit << " in " << batches_.size() << " batches, after "
                << sends_ << " requests (" << resends_ << " of them sent again); "
                << trajectory_subscriber_.getNumPublishers()
                << " rollout workers registered on " << trajectory_subscriber_.getTopic();
        if (dropped_ > 0) {
          message << "; dropped " << dropped_
                  << " batches of other runs, policy versions or requests";
        }
        if (rejected_ > 0) {
          message << "; rejected " << rejected_ << " batches (last: " << last_rejection_ << ")";
        }
        if (trajectory_subscriber_.getNumPublishers() == 0) {
          message << ". Start rollout nodes for task " << settings_.task
                  << " (roslaunch trpo_ros train.launch starts them)";
        }
        *error = message.str();
        break;
      }
      // Ask again for what is missing when every asked worker answered (a request is
      // capped at ~max_request_steps), or when some answered and the others are late by
      // more than twice the first answer's time: those are presumed gone, and their
      // answers still count if they come.
      const bool all_answered = answers_this_request_ >= expected_answers_;
      const double straggler_wait = std::max(1.0, 2.0 * first_answer_seconds_);
      const bool stalled = answers_this_request_ > 0 &&
                           (now - last_batch_time_).toSec() >= straggler_wait;
      if (all_answered || stalled) {
        requestLocked(request_id_ + 1, needed - collected_, answers_this_request_);
      } else if ((now - std::max(last_batch_time_, sent_time_)).toSec() >= kResendSeconds) {
        // Nothing for a while: the request, or every answer to it, may have been lost
        // (a connection not made yet, a worker that died). Workers answer a request
        // sent again once more (without sampling it again if they already did).
        resendLocked();
      }
      data_arrived_.wait_for(lock, std::chrono::milliseconds(20));
    }
    collecting_ = false;
    prefetched_ = false;
    last_workers_ = responders_.size();
    std::sort(batches_.begin(), batches_.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    batches->clear();
    std::set<std::string> senders;
    for (auto& entry : batches_) {
      senders.insert(entry.first.second);
      batches->push_back(std::move(entry.second));
    }
    senders_.clear();
    for (const std::string& sender : senders) senders_ += (senders_.empty() ? "" : ", ") + sender;
    batches_.clear();
  }
  publishIdle();
  *seconds = (ros::WallTime::now() - start).toSec();
  return ok;
}

void LearnerRos::onTrajectories(const TrajectoryBatch::ConstPtr& msg) {
  // Nothing may escape a subscriber callback (it would end the spinner thread).
  try {
    receiveBatch(msg);
  } catch (const std::exception& e) {
    ROS_ERROR_STREAM_THROTTLE_NAMED(5.0, kLog, "learner: a batch of " << msg->worker
                                                                  << " failed: " << e.what());
  }
}

void LearnerRos::receiveBatch(const TrajectoryBatch::ConstPtr& msg) {
  const auto key = std::make_pair(msg->request_id, msg->worker);
  std::shared_ptr<const StochasticPolicy> policy;  // of the version being gathered
  {
    std::lock_guard<std::mutex> lock(data_mutex_);
    if (!collecting_ || msg->run_id != run_id_ || msg->policy_version != collect_version_ ||
        msg->request_id == 0 || msg->request_id > request_id_ || answered_.count(key)) {
      ++dropped_;
      ROS_DEBUG_STREAM_NAMED(kLog, "learner: dropped a batch of " << msg->worker << " (version "
                                                                  << msg->policy_version
                                                                  << ", request "
                                                                  << msg->request_id << ", run '"
                                                                  << msg->run_id << "')");
      return;
    }
    policy = screen_policy_;
  }
  ExperienceBatch batch;
  try {
    if (msg->task != settings_.task) {
      throw std::invalid_argument("task is '" + msg->task + "', the learner trains '" +
                                  settings_.task + "'");
    }
    checkShape(*msg, shape_);
    const bool vine = settings_.mode == "vine";
    if (vine && (msg->vine_states == 0 ||
                 msg->vine_actions_per_state !=
                     static_cast<std::uint32_t>(settings_.vine.actions_per_state))) {
      throw std::invalid_argument("mode vine needs vine states with " +
                                  std::to_string(settings_.vine.actions_per_state) +
                                  " actions each");
    }
    if (!vine && (msg->vine_states != 0 || msg->num_steps == 0)) {
      throw std::invalid_argument("mode single_path needs steps and no vine data");
    }
    batch = fromMsg(*msg);
    screenExperience(batch, *policy, bounds_);
  } catch (const std::invalid_argument& error) {
    ROS_ERROR_STREAM_THROTTLE_NAMED(5.0, kLog, "learner: rejected a batch of " << msg->worker
                                                                            << ": "
                                                                            << error.what());
    std::lock_guard<std::mutex> lock(data_mutex_);
    ++rejected_;
    last_rejection_ = msg->worker + ": " + error.what();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(data_mutex_);
    if (!collecting_ || msg->policy_version != collect_version_ || answered_.count(key)) return;
    // A worker that answered is alive, also when its batch is not needed: the next
    // gathering splits over it (counting only the batches used would shrink the split
    // whenever a few answers fill the batch, and then the rest are dropped every time).
    responders_.insert(msg->worker);
    // Full already: a second late answer may come in before gather() wakes up and stops;
    // an iteration's batch is never larger than it needs to be.
    if (collected_ >= batchAmount()) {
      ++dropped_;
      return;
    }
    answered_.insert(key);
    last_batch_time_ = ros::WallTime::now();
    if (msg->request_id == request_id_ && answers_this_request_++ == 0) {
      first_answer_seconds_ = (last_batch_time_ - request_time_).toSec();
    }
    collected_ += amountOf(*msg);
    batches_.emplace_back(key, std::move(batch));
  }
  data_arrived_.notify_all();
}

bool LearnerRos::runIteration(bool another, TrainingStats* stats, std::string* error) {
  std::lock_guard<std::mutex> lock(train_mutex_);
  std::vector<ExperienceBatch> batches;
  double sampling_seconds = 0.0;
  if (!gather(&batches, &sampling_seconds, error)) return false;
  if (!commitIteration(batches, sampling_seconds, another, stats, error)) return false;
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
  PolicyFileContents contents;
  {
    std::lock_guard<std::mutex> lock(policy_mutex_);
    contents = policy_;
  }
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
  while (ros::ok()) {
    {
      std::lock_guard<std::mutex> lock(data_mutex_);
      if (stopping_) return;
    }
    std::uint64_t done = 0;
    {
      std::lock_guard<std::mutex> lock(train_mutex_);
      done = trainer_->iteration();
    }
    if (done >= static_cast<std::uint64_t>(settings_.iterations)) {
      ROS_INFO_STREAM_NAMED(kLog, "learner: trained " << done << " iterations; policy in '"
                                                      << policy_path_ << "'; shutting down");
      ros::requestShutdown();
      return;
    }
    TrainingStats stats;
    std::string error;
    if (iterate(done + 1 < static_cast<std::uint64_t>(settings_.iterations), &stats, &error)) {
      continue;
    }
    int failures = 0;
    {
      std::lock_guard<std::mutex> lock(failures_mutex_);
      failures = consecutive_failures_;
    }
    if (failures < settings_.max_failed_iterations) {
      ROS_ERROR_STREAM_NAMED(kLog, "learner: " << error << "; retrying (failed iteration "
                                               << failures << " of at most "
                                               << settings_.max_failed_iterations
                                               << " in a row, ~max_failed_iterations)");
      continue;
    }
    std::ostringstream why;
    why << failures << " consecutive iterations failed (~max_failed_iterations "
        << settings_.max_failed_iterations << "); the last: " << error;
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
  std::uint64_t workers = 0;
  {
    std::lock_guard<std::mutex> lock(data_mutex_);
    workers = last_workers_;
  }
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
