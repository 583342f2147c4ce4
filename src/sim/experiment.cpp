#include "trpo_ros/sim/experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "trpo_ros/core/progress_csv.h"
#include "trpo_ros/sim/deployable_policy.h"

namespace trpo_ros {
namespace {

// Reset-noise stream of the evaluation environment: apart from every sampler's stream.
constexpr std::uint64_t kEvalStream = 0x6576616cULL;  // "eval"

double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

double parseDouble(const std::string& key, const std::string& text) {
  const std::string t = trim(text);
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(t, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (t.empty() || used != t.size() || !std::isfinite(value)) {
    throw std::invalid_argument("parameter " + key + ": '" + text + "' is not a finite number");
  }
  return value;
}

int parseInt(const std::string& key, const std::string& text) {
  const double value = parseDouble(key, text);
  if (value != std::floor(value) || std::fabs(value) > std::numeric_limits<int>::max()) {
    throw std::invalid_argument("parameter " + key + ": '" + text + "' is not an integer");
  }
  return static_cast<int>(value);
}

bool parseBool(const std::string& key, const std::string& text) {
  const std::string t = trim(text);
  if (t == "true" || t == "True") return true;
  if (t == "false" || t == "False") return false;
  throw std::invalid_argument("parameter " + key + ": '" + text + "' is not true or false");
}

std::vector<int> parseIntList(const std::string& key, const std::string& text) {
  const std::string t = trim(text);
  if (t.size() < 2 || t.front() != '[' || t.back() != ']') {
    throw std::invalid_argument("parameter " + key + ": '" + text +
                                "' is not a list like [64, 64]");
  }
  std::vector<int> values;
  std::istringstream items(t.substr(1, t.size() - 2));
  std::string item;
  while (std::getline(items, item, ',')) {
    if (trim(item).empty() && values.empty() && items.eof()) break;  // "[]"
    values.push_back(parseInt(key, item));
  }
  return values;
}

// setExperimentParameter parses a value by the type of its field.
void assign(const std::string& key, const std::string& text, double* field) {
  *field = parseDouble(key, text);
}
void assign(const std::string& key, const std::string& text, int* field) {
  *field = parseInt(key, text);
}
void assign(const std::string& key, const std::string& text, bool* field) {
  *field = parseBool(key, text);
}
void assign(const std::string& key, const std::string& text, std::vector<int>* field) {
  *field = parseIntList(key, text);
}
// The algorithm decides the step rule (stepRuleOf); the config's is not used.
void assign(const std::string&, const std::string&, StepRule*) {}

// The experiment's own knobs, beside forEachTrainingParameter's: the derivative-free
// searches', the samplers' episode continuation and their number.
template <typename Visitor>
void forEachExperimentParameter(ExperimentSettings* s, Visitor&& visit) {
  visit("continue_episodes", &s->continue_episodes);
  visit("workers", &s->workers);
  visit("cem/population", &s->cem.population);
  visit("cem/elite_fraction", &s->cem.elite_fraction);
  visit("cem/initial_std", &s->cem.initial_std);
  visit("cem/extra_std", &s->cem.extra_std);
  visit("cem/extra_std_generations", &s->cem.extra_std_generations);
  visit("cma_es/population", &s->cma_es.population);
  visit("cma_es/initial_sigma", &s->cma_es.initial_sigma);
}

StepRule stepRuleOf(const std::string& algorithm) {
  if (algorithm == "natural_gradient") return StepRule::kNaturalGradientFixedStep;
  if (algorithm == "empirical_fisher") return StepRule::kEmpiricalFisher;
  if (algorithm == "max_kl") return StepRule::kMaxKl;
  return StepRule::kTrpo;
}

}  // namespace

const std::vector<std::string>& experimentAlgorithms() {
  static const std::vector<std::string> names = {
      "single_path", "vine", "natural_gradient", "empirical_fisher", "max_kl", "cem", "cma_es"};
  return names;
}

void setExperimentParameter(const std::string& key, const std::string& value,
                            ExperimentSettings* settings) {
  bool found = false;
  const auto set = [&](const char* name, auto* field) {
    if (found || key != name) return;
    found = true;
    assign(key, value, field);
  };
  forEachTrainingParameter(settings, set);
  forEachExperimentParameter(settings, set);
  const std::vector<std::string>& transport = transportParameterNames();
  if (!found && std::find(transport.begin(), transport.end(), key) == transport.end()) {
    throw std::invalid_argument("unknown parameter '" + key +
                                "' (the learner's names, e.g. trpo/max_kl, vine/trunks, or "
                                "cem/..., cma_es/..., continue_episodes, workers)");
  }
}

const std::string& experimentProgressHeader() {
  static const std::string header = progressHeader() + ",eval_return";
  return header;
}

std::string experimentProgressLine(const ExperimentRow& row) {
  return progressRow(row.result, row.wall_seconds, row.sampling_seconds) + ',' +
         exactNumber(row.eval_return) + '\n';
}

Experiment::Experiment(const ExperimentSettings& settings) : settings_(settings) {
  const std::vector<std::string>& algorithms = experimentAlgorithms();
  if (std::find(algorithms.begin(), algorithms.end(), settings_.algorithm) == algorithms.end()) {
    throw std::invalid_argument("unknown algorithm '" + settings_.algorithm +
                                "': single_path, vine, natural_gradient, empirical_fisher, "
                                "max_kl, cem or cma_es");
  }
  if (settings_.iterations < 0) throw std::invalid_argument("iterations must be >= 0");
  if (settings_.iterations == 0 && !(settings_.total_steps > 0.0)) {
    throw std::invalid_argument("total_steps must be > 0 when iterations is 0");
  }
  if (settings_.eval_episodes < 1) throw std::invalid_argument("eval_episodes must be >= 1");
  if (settings_.eval_every < 1) throw std::invalid_argument("eval_every must be >= 1");
  if (settings_.workers < 1 || (settings_.workers > 1 && settings_.algorithm == "vine") ||
      settings_.workers > settings_.batch_steps) {
    throw std::invalid_argument("workers must be >= 1 and at most batch_steps (vine: 1), got " +
                                std::to_string(settings_.workers));
  }

  EnvironmentSettings environment;
  environment.task = settings_.task;
  environment.task_file = settings_.task_file;
  environment.task_directory = settings_.task_directory;
  environment.seed = settings_.seed;
  environment_ = std::make_unique<Environment>(environment);
  const EnvironmentSettings training_environment = environment;
  environment.stream = kEvalStream;
  // Evaluations run the nominal model: sim-to-real terms are for training (config/tasks.md).
  environment.nominal = true;
  eval_environment_ = std::make_unique<Environment>(environment);

  PolicyArchitecture& a = settings_.policy;
  a.distribution = environment_->isDiscrete() ? "categorical" : "gaussian";
  a.observation_size = environment_->observationSize();
  a.action_size = environment_->isDiscrete() ? environment_->numActions()
                                             : environment_->actionSize();
  eval_policy_ = std::make_unique<StochasticPolicy>(a, settings_.seed);
  action_.resize(eval_policy_->actionSize());

  if (derivativeFree()) {
    const int n = eval_policy_->numNetworkParameters();
    candidate_theta_ = eval_policy_->theta();
    const Eigen::VectorXd initial = candidate_theta_.head(n);
    if (settings_.algorithm == "cem") {
      cem_ = std::make_unique<CrossEntropyMethod>(initial, settings_.cem, settings_.seed);
    } else {
      cma_es_ = std::make_unique<CmaEs>(initial, settings_.cma_es, settings_.seed);
    }
    return;
  }
  settings_.trainer.trpo.step_rule = stepRuleOf(settings_.algorithm);
  if (settings_.trainer.reward_normalization.enabled &&
      (settings_.algorithm == "vine" || !settings_.continue_episodes)) {
    // The running returns follow each worker's episodes from batch to batch.
    throw std::invalid_argument(
        "reward_normalization/enabled true needs single-path sampling with continue_episodes "
        "true (algorithm " + settings_.algorithm + ", continue_episodes " +
        (settings_.continue_episodes ? "true" : "false") + ")");
  }
  trainer_ = std::make_unique<Trainer>(a, settings_.trainer, settings_.seed);
  if (settings_.algorithm == "vine") {
    VineSettings v = settings_.vine;
    v.gamma = settings_.trainer.gamma;
    v.seed = settings_.seed;
    v.worker_id = 0;
    v.continue_episodes = settings_.continue_episodes;
    vine_ = std::make_unique<VineSampler>(environment_.get(), v);
  } else {
    SinglePathSettings p;
    p.num_steps = (settings_.batch_steps + settings_.workers - 1) / settings_.workers;
    p.seed = settings_.seed;
    p.continue_episodes = settings_.continue_episodes;
    for (int w = 0; w < settings_.workers; ++w) {
      Environment* worker_environment = environment_.get();
      if (w > 0) {
        worker_environments_.push_back(std::make_unique<Environment>(training_environment));
        worker_environment = worker_environments_.back().get();
      }
      p.worker_id = static_cast<std::uint64_t>(w);  // the sampler seeds its environment's streams
      single_path_.push_back(std::make_unique<SinglePathSampler>(worker_environment, p));
    }
  }
}

Experiment::~Experiment() = default;

bool isDerivativeFree(const std::string& algorithm) {
  return algorithm == "cem" || algorithm == "cma_es";
}

bool Experiment::derivativeFree() const { return isDerivativeFree(settings_.algorithm); }

bool Experiment::done() const {
  if (settings_.iterations > 0) return iteration_ >= static_cast<std::uint64_t>(settings_.iterations);
  return static_cast<double>(env_steps_) >= settings_.total_steps;
}

int Experiment::numParameters() const {
  return derivativeFree() ? eval_policy_->numNetworkParameters() : eval_policy_->numParameters();
}

double Experiment::episodeReturn(Environment* environment, std::uint64_t* steps) {
  environment->reset();
  double total = 0.0;
  while (true) {
    eval_policy_->meanAction(environment->observation(), action_);
    const StepResult r = environment->step(action_);
    total += r.reward;
    ++*steps;
    if (r.done()) return total;
  }
}

PolicyFileContents Experiment::policyFile() const {
  if (!trainer_) {
    throw std::invalid_argument("algorithm " + settings_.algorithm +
                                " searches parameters; it trains no policy to save");
  }
  return deployablePolicy(*environment_, trainer_->policy(), trainer_->policyVersion());
}

double Experiment::evaluate(const Eigen::Ref<const Eigen::VectorXd>& theta) {
  eval_policy_->setTheta(theta);
  eval_environment_->seed(settings_.seed, kEvalStream);
  std::uint64_t steps = 0;
  double sum = 0.0;
  for (int e = 0; e < settings_.eval_episodes; ++e) sum += episodeReturn(eval_environment_.get(), &steps);
  return sum / settings_.eval_episodes;
}

double Experiment::evaluateIfDue(const Eigen::Ref<const Eigen::VectorXd>& theta) {
  const bool due = iteration_ % static_cast<std::uint64_t>(settings_.eval_every) == 0 || done();
  return due ? evaluate(theta) : std::numeric_limits<double>::quiet_NaN();
}

ExperimentRow Experiment::step() {
  if (iteration_ == 0) start_seconds_ = nowSeconds();
  ExperimentRow row = derivativeFree() ? derivativeFreeStep() : trpoStep();
  row.wall_seconds = nowSeconds() - start_seconds_;
  return row;
}

ExperimentRow Experiment::trpoStep() {
  ExperimentRow row;
  const double sample_start = nowSeconds();
  std::vector<ExperienceBatch> batches(vine_ ? 1 : single_path_.size());
  StochasticPolicy sampling_policy = trainer_->policy();
  for (std::size_t w = 0; w < batches.size(); ++w) {
    batches[w].policy_version = trainer_->policyVersion();
    batches[w].worker = std::to_string(w);  // worker ids, as the samplers' streams
  }
  if (vine_) {
    vine_->sample(&sampling_policy, &batches[0]);
  } else {
    for (std::size_t w = 0; w < single_path_.size(); ++w) {
      single_path_[w]->sample(&sampling_policy, &batches[w].paths);
    }
  }
  row.sampling_seconds = nowSeconds() - sample_start;
  row.result = trainer_->update(batches);
  iteration_ = trainer_->iteration();
  env_steps_ = trainer_->envSteps();
  // The evaluation runs the trained policy with its own normaliser.
  *eval_policy_ = trainer_->policy();
  row.eval_return = evaluateIfDue(trainer_->policy().theta());
  return row;
}

ExperimentRow Experiment::derivativeFreeStep() {
  ExperimentRow row;
  const double sample_start = nowSeconds();
  const Eigen::MatrixXd& candidates = cem_ ? cem_->ask() : cma_es_->ask();
  const int n = static_cast<int>(candidates.rows());
  Eigen::VectorXd scores(candidates.cols());
  std::uint64_t steps = 0;
  for (Eigen::Index c = 0; c < candidates.cols(); ++c) {
    candidate_theta_.head(n) = candidates.col(c);
    eval_policy_->setTheta(candidate_theta_);
    scores(c) = episodeReturn(environment_.get(), &steps);
  }
  row.sampling_seconds = nowSeconds() - sample_start;
  const double update_start = nowSeconds();
  if (cem_) {
    cem_->tell(scores);
  } else {
    cma_es_->tell(scores);
  }
  ++iteration_;
  env_steps_ += steps;

  IterationResult& r = row.result;
  r.update_seconds = nowSeconds() - update_start;
  r.iteration = iteration_;
  r.policy_version = static_cast<std::uint32_t>(iteration_);
  r.env_steps = env_steps_;
  r.batch_env_steps = steps;
  r.episodes = static_cast<int>(candidates.cols());
  r.mean_return = scores.mean();
  r.samples = static_cast<int>(steps);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.trpo.accepted = true;
  r.trpo.mean_kl = r.trpo.max_kl = r.trpo.entropy = nan;
  r.trpo.surrogate_before = r.trpo.surrogate_after = nan;
  r.trpo.actual_improvement = r.trpo.expected_improvement = r.trpo.cg_residual = nan;
  r.value_loss = nan;

  candidate_theta_.head(n) = cem_ ? cem_->mean() : cma_es_->mean();
  row.eval_return = evaluateIfDue(candidate_theta_);
  return row;
}

std::int64_t Experiment::divergences() const {
  std::int64_t total = environment_->divergences() + eval_environment_->divergences();
  for (const auto& environment : worker_environments_) total += environment->divergences();
  return total;
}

}  // namespace trpo_ros
