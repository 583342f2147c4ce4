#include "trpo_ros/sim/robustness_evaluation.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <mujoco/mujoco.h>

#include "trpo_ros/sim/environment.h"

namespace trpo_ros {
namespace {

RandomizationTerm fixedScale(RandomizedQuantity quantity, double value, const char* key) {
  RandomizationTerm term;
  term.quantity = quantity;
  term.low = term.high = value;
  term.key = key;
  return term;
}

std::unique_ptr<Environment> makeEnvironment(const Task& task) {
  EnvironmentSettings settings;
  settings.task_definition = task;
  return std::make_unique<Environment>(settings);
}

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.10g", value);
  return buffer;
}

}  // namespace

double observationNoiseScale(const ObservationEntry& entry) {
  switch (entry.quantity) {
    case Quantity::kJointPosition: return 0.01;
    case Quantity::kJointVelocity: return std::isfinite(entry.clip) ? 0.075 * entry.clip : 1.5;
    case Quantity::kBaseLinearVelocity: return 0.1;
    case Quantity::kBaseAngularVelocity: return 0.2;
    case Quantity::kBaseQuaternion:
    case Quantity::kBaseGravity: return 0.05;
    case Quantity::kBaseHeight: return 0.01;
    case Quantity::kBaseTilt: return 0.05;
    default: return 0.0;
  }
}

Task perturbedTask(const Task& task, const WorldPerturbation& world, const std::string& push_body) {
  Task out = task;
  Robustness& r = out.robustness;
  r = Robustness();
  if (world.mass_scale != 1.0) {
    r.randomization.push_back(
        fixedScale(RandomizedQuantity::kBodyMass, world.mass_scale, "sweep mass_scale"));
  }
  if (world.friction_scale != 1.0) {
    r.randomization.push_back(fixedScale(RandomizedQuantity::kGeomFriction, world.friction_scale,
                                         "sweep friction_scale"));
  }
  if (world.motor_strength != 1.0) {
    r.randomization.push_back(fixedScale(RandomizedQuantity::kActuatorStrength,
                                         world.motor_strength, "sweep motor_strength"));
  }
  if (world.action_delay > 0.0) {
    r.action_delay.enabled = true;
    r.action_delay.low = r.action_delay.high = world.action_delay;
  }
  if (world.observation_noise > 0.0) {
    // One term per current-value observation entry (history entries repeat their noisy
    // values), by its index.
    for (std::size_t i = 0; i < task.observation.size(); ++i) {
      const ObservationEntry& entry = task.observation[i];
      const double scale = observationNoiseScale(entry) * world.observation_noise;
      if (entry.lag != 0 || scale <= 0.0) continue;
      ObservationNoiseTerm term;
      term.index = static_cast<int>(i);
      term.scale = scale;
      term.key = "sweep observation_noise (" + entry.key + ")";
      r.observation_noise.push_back(term);
    }
  }
  if (world.push > 0.0) {
    PushTerm push;
    push.kind = PushKind::kVelocity;
    push.body = push_body.empty() ? rootBody(task) : push_body;
    push.axes = {0, 1};
    push.low = -world.push;
    push.high = world.push;
    push.interval_low = push.interval_high = kPushIntervalSeconds;
    push.key = "sweep push";
    r.perturbation.push_back(push);
  }
  return out;
}

std::string rootBody(const Task& task) {
  Task nominal = task;
  nominal.robustness = Robustness();
  const std::unique_ptr<Environment> environment = makeEnvironment(nominal);
  const mjModel* model = environment->model();
  int best = -1;
  for (int b = 1; b < model->nbody; ++b) {
    if (model->body_parentid[b] == 0 &&
        (best < 0 || model->body_subtreemass[b] > model->body_subtreemass[best])) {
      best = b;
    }
  }
  if (best < 0) throw ModelError(task.model_file + ": the model has no body to push");
  return mj_id2name(model, mjOBJ_BODY, best);
}

void checkPolicyFitsTask(const PolicyFileContents& policy, const Task& task) {
  const std::string context = "the policy (task " + policy.task + ") does not fit task " +
                              task.name + " (" + task.source_file + "): ";
  if (policy.task != task.name) {
    throw std::invalid_argument(context + "it was trained on task " + policy.task +
                                "; give its task file with --task-file");
  }
  if (policy.architecture.observation_size != task.observationSize()) {
    throw std::invalid_argument(context + "observation size " +
                                std::to_string(policy.architecture.observation_size) +
                                ", the task's " + std::to_string(task.observationSize()));
  }
  if (policy.architecture.action_size != task.actionSize() &&
      !(task.isDiscrete() && policy.architecture.action_size == task.numActions())) {
    throw std::invalid_argument(context + "action size " +
                                std::to_string(policy.architecture.action_size) +
                                ", the task's " + std::to_string(task.actionSize()));
  }
  if (policy.joint_names != task.observationJoints()) {
    throw std::invalid_argument(context + "observation joints [" + joinNames(policy.joint_names) +
                                "], the task's [" + joinNames(task.observationJoints()) + "]");
  }
}

double CellResult::mean() const {
  return std::accumulate(returns.begin(), returns.end(), 0.0) / static_cast<double>(returns.size());
}

double CellResult::std() const {
  const double m = mean();
  double sum = 0.0;
  for (double r : returns) sum += (r - m) * (r - m);
  return std::sqrt(sum / static_cast<double>(returns.size()));
}

double CellResult::min() const { return *std::min_element(returns.begin(), returns.end()); }

CellResult evaluateCell(const PolicyFileContents& policy, const Task& task,
                        const WorldPerturbation& world, int episodes, std::uint64_t seed,
                        const std::string& push_body) {
  if (episodes < 1) throw std::invalid_argument("episodes must be >= 1");
  const std::unique_ptr<Environment> environment =
      makeEnvironment(perturbedTask(task, world, push_body));
  StochasticPolicy actor = makePolicy(policy);
  Eigen::VectorXd action(actor.actionSize());
  CellResult result;
  for (int e = 0; e < episodes; ++e) {
    environment->seed(seed, static_cast<std::uint64_t>(e));
    environment->reset();
    double total = 0.0;
    int steps = 0;
    while (true) {
      actor.meanAction(environment->observation(), action);
      const StepResult r = environment->step(action);
      total += r.reward;
      ++steps;
      if (r.done()) {
        if (r.terminated) ++result.falls;
        if (r.diverged) ++result.diverged;
        break;
      }
    }
    result.returns.push_back(total);
    result.steps.push_back(steps);
  }
  return result;
}

std::vector<CellResult> evaluateGrid(
    const PolicyFileContents& policy, const Task& task, const std::vector<GridCell>& cells,
    const GridEvaluation& settings,
    const std::function<void(std::size_t, const CellResult&)>& progress) {
  if (settings.episodes < 1) throw std::invalid_argument("episodes must be >= 1");
  if (settings.threads < 1) throw std::invalid_argument("threads must be >= 1");
  checkPolicyFitsTask(policy, task);
  // Resolved once, so no cell loads the model only to find the body.
  const std::string push_body = settings.push_body.empty() ? rootBody(task) : settings.push_body;
  std::vector<CellResult> results(cells.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex mutex;
  auto work = [&] {
    for (std::size_t i = next++; i < cells.size() && !failed; i = next++) {
      try {
        results[i] = evaluateCell(policy, task, cells[i].world, settings.episodes, settings.seed,
                                  push_body);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!failed.exchange(true)) error = std::current_exception();
        return;
      }
      if (progress) {
        std::lock_guard<std::mutex> lock(mutex);
        progress(i, results[i]);
      }
    }
  };
  const int count = std::min<int>(settings.threads, static_cast<int>(cells.size()));
  std::vector<std::thread> threads;
  for (int t = 1; t < count; ++t) threads.emplace_back(work);
  work();
  for (std::thread& thread : threads) thread.join();
  if (error) std::rethrow_exception(error);
  return results;
}

std::string robustnessCsv(const std::vector<GridCell>& cells,
                          const std::vector<CellResult>& results) {
  if (cells.size() != results.size() || cells.empty()) {
    throw std::invalid_argument("robustnessCsv: one result per cell needed");
  }
  // The nominal cell is the grid's first (robustnessGrid).
  const double nominal = results.front().mean();
  std::ostringstream out;
  out << "cell,swept";
  for (const std::string& key : sweepKeys()) out << ',' << key;
  out << ",episodes,mean_return,std_return,min_return,falls,mean_steps,fraction_of_nominal,"
         "diverged\n";
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const CellResult& r = results[i];
    out << i << ',' << cells[i].swept;
    for (const std::string& key : sweepKeys()) out << ',' << number(cells[i].world.get(key));
    const double steps = std::accumulate(r.steps.begin(), r.steps.end(), 0.0) / r.steps.size();
    out << ',' << r.returns.size() << ',' << number(r.mean()) << ',' << number(r.std()) << ','
        << number(r.min()) << ',' << r.falls << ',' << number(steps) << ','
        << number(nominal != 0.0 ? r.mean() / nominal : std::nan("")) << ',' << r.diverged
        << '\n';
  }
  return out.str();
}

}  // namespace trpo_ros
