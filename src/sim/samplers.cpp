#include "trpo_ros/sim/samplers.h"

#include <sstream>
#include <stdexcept>

namespace trpo_ros {

namespace {

// Stream numbers per worker: each purpose its own generator.
enum Purpose : std::uint64_t { kResetNoise = 0, kPolicyNoise = 1, kVineChoices = 2, kPurposes = 3 };

std::uint64_t stream(std::uint64_t worker_id, Purpose purpose) {
  return worker_id * kPurposes + purpose;
}

void checkPolicyFits(const StochasticPolicy& policy, const Environment& environment) {
  const Task& task = environment.task();
  const int expected_actions = task.isDiscrete() ? task.numActions() : task.controlSize();
  if (policy.observationSize() != task.observationSize() ||
      policy.isDiscrete() != task.isDiscrete() ||
      policy.architecture().action_size != expected_actions) {
    std::ostringstream message;
    message << "policy (" << policy.architecture().distribution << ", "
            << policy.observationSize() << " observations, action size "
            << policy.architecture().action_size << ") does not fit task '" << task.name << "' ("
            << (task.isDiscrete() ? "categorical" : "gaussian") << ", " << task.observationSize()
            << " observations, action size " << expected_actions << ")";
    throw std::invalid_argument(message.str());
  }
}

// Policy noise: N(0, I) for a Gaussian, U[0, 1) for a categorical (inverse CDF).
void drawNoise(const StochasticPolicy& policy, Rng* rng, Eigen::VectorXd* noise) {
  if (policy.isDiscrete()) {
    rng->fillUniform(0.0, 1.0, *noise);
  } else {
    rng->fillNormal(*noise);
  }
}

// Sizes a path batch for num_steps samples; the only allocations of a batch.
void preparePathBatch(const StochasticPolicy& policy, int num_steps, PathBatch* batch) {
  batch->observations.resize(policy.observationSize(), num_steps);
  batch->actions.resize(policy.actionSize(), num_steps);
  batch->rewards.resize(num_steps);
  batch->distributions.resize(policy.distributionSize(), num_steps);
  batch->segment_ends.clear();
  batch->segment_ends.reserve(static_cast<std::size_t>(num_steps));
  batch->segment_terminal.clear();
  batch->segment_terminal.reserve(static_cast<std::size_t>(num_steps));
  batch->final_observations.resize(policy.observationSize(), num_steps);
  batch->episode_returns.clear();
  batch->episode_returns.reserve(static_cast<std::size_t>(num_steps));
  batch->simulator_steps = 0;
}

void finishPathBatch(PathBatch* batch) {
  batch->final_observations.conservativeResize(Eigen::NoChange,
                                               static_cast<Eigen::Index>(batch->segment_ends.size()));
}

// Runs `count` steps into columns [first, first + count) of a prepared batch,
// appending segments. The episode in `episode` continues (a new one starts from a reset
// when none is in progress); the batch's last segment is cut there, non-terminal, and
// the episode goes on in the next call. An episode's return is recorded in the batch
// where it ends, summed over every batch it ran through. before_step(column) sees the
// state before each action.
template <class BeforeStep>
void runPath(Environment* env, StochasticPolicy* policy, Rng* noise_rng, Eigen::VectorXd* noise,
             int first, int count, PathBatch* batch, EpisodeProgress* episode,
             BeforeStep before_step) {
  for (int i = 0; i < count; ++i) {
    if (!episode->in_progress) {
      env->reset();
      *episode = EpisodeProgress{true, 0, 0.0};
    }
    const int t = first + i;
    before_step(t);
    drawNoise(*policy, noise_rng, noise);
    batch->observations.col(t) = env->observation();
    policy->act(env->observation(), *noise, batch->distributions.col(t), batch->actions.col(t));
    const StepResult result = env->step(batch->actions.col(t));
    batch->rewards[t] = result.reward;
    episode->episode_return += result.reward;
    ++episode->steps;
    const bool last = i + 1 == count;
    if (result.done() || last) {
      const auto segment = static_cast<Eigen::Index>(batch->segment_ends.size());
      batch->segment_ends.push_back(t + 1);
      batch->segment_terminal.push_back(result.terminated);
      batch->final_observations.col(segment) = env->observation();
      if (result.done()) {
        batch->episode_returns.push_back(episode->episode_return);
        episode->in_progress = false;
      }
    }
  }
  batch->simulator_steps += static_cast<std::uint64_t>(count);
}

}  // namespace

SinglePathSampler::SinglePathSampler(Environment* environment, const SinglePathSettings& settings)
    : environment_(environment),
      settings_(settings),
      noise_rng_(settings.seed, stream(settings.worker_id, kPolicyNoise)) {
  setNumSteps(settings.num_steps);
  environment_->seed(settings.seed, stream(settings.worker_id, kResetNoise));
}

void SinglePathSampler::setNumSteps(int num_steps) {
  if (num_steps < 1) {
    throw std::invalid_argument("SinglePathSettings.num_steps must be >= 1, got " +
                                std::to_string(num_steps));
  }
  settings_.num_steps = num_steps;
}

void SinglePathSampler::sample(StochasticPolicy* policy, PathBatch* batch) {
  checkPolicyFits(*policy, *environment_);
  noise_.resize(policy->noiseSize());
  preparePathBatch(*policy, settings_.num_steps, batch);
  if (!settings_.continue_episodes) episode_.in_progress = false;
  runPath(environment_, policy, &noise_rng_, &noise_, 0, settings_.num_steps, batch, &episode_,
          [](int) {});
  finishPathBatch(batch);
}

VineSampler::VineSampler(Environment* environment, const VineSettings& settings)
    : environment_(environment),
      settings_(settings),
      trunk_rng_(settings.seed, stream(settings.worker_id, kPolicyNoise)),
      choice_rng_(settings.seed, stream(settings.worker_id, kVineChoices)) {
  checkSettings(settings);
  checkActionsPerState(settings.actions_per_state);
  environment_->seed(settings.seed, stream(settings.worker_id, kResetNoise));
}

void VineSampler::checkSettings(const VineSettings& s) {
  if (s.num_trunks < 1 || s.trunk_length < 1 || s.q_values_per_batch < 1 ||
      s.actions_per_state < 1 || s.rollout_length < 1) {
    throw std::invalid_argument(
        "VineSettings: num_trunks, trunk_length, q_values_per_batch, actions_per_state and "
        "rollout_length must all be >= 1");
  }
  if (!(s.gamma >= 0.0 && s.gamma <= 1.0)) {
    throw std::invalid_argument("VineSettings.gamma must lie in [0, 1], got " + std::to_string(s.gamma));
  }
  const int states = s.q_values_per_batch / s.actions_per_state;
  if (states < 1) {
    throw std::invalid_argument("VineSettings: q_values_per_batch " +
                                std::to_string(s.q_values_per_batch) + " < actions_per_state " +
                                std::to_string(s.actions_per_state) + " gives no states");
  }
  if (static_cast<long long>(states) > static_cast<long long>(s.num_trunks) * s.trunk_length) {
    throw std::invalid_argument("VineSettings: rollout set of " + std::to_string(states) +
                                " states exceeds the " +
                                std::to_string(static_cast<long long>(s.num_trunks) * s.trunk_length) +
                                " trunk states");
  }
}

void VineSampler::setBatchSettings(const VineSettings& settings) {
  checkSettings(settings);
  checkActionsPerState(settings.actions_per_state);
  const std::uint64_t seed = settings_.seed, worker_id = settings_.worker_id;
  settings_ = settings;
  settings_.seed = seed;
  settings_.worker_id = worker_id;
}

int VineSampler::numStates() const {
  return settings_.q_values_per_batch / settings_.actions_per_state;
}

void VineSampler::checkActionsPerState(int actions_per_state) const {
  const Environment& env = *environment_;
  if (actions_per_state < 1) {
    throw std::invalid_argument("vine: actions per state must be >= 1, got " +
                                std::to_string(actions_per_state));
  }
  if (env.isDiscrete() && actions_per_state != env.numActions()) {
    throw std::invalid_argument("vine: task '" + env.task().name + "' is discrete with " +
                                std::to_string(env.numActions()) +
                                " actions; the vine tries each once, so actions per state must be " +
                                std::to_string(env.numActions()) + ", got " +
                                std::to_string(actions_per_state));
  }
}

void VineSampler::proposeActions(const Eigen::Ref<const Eigen::VectorXd>& distribution,
                                 int actions_per_state, StochasticPolicy* policy, Rng* rng,
                                 Eigen::Ref<Eigen::MatrixXd> actions) {
  for (int k = 0; k < actions_per_state; ++k) {
    if (policy->isDiscrete()) {
      actions(0, k) = k;
    } else {
      drawNoise(*policy, rng, &noise_);
      policy->distribution().sample(distribution, noise_, actions.col(k));
    }
  }
}

double VineSampler::branchReturn(const Eigen::Ref<const Eigen::VectorXd>& action, Rng noise_rng,
                                 int rollout_length, StochasticPolicy* policy, std::uint64_t* steps) {
  Environment* env = environment_;
  StepResult result = env->step(action);
  double q = result.reward;
  double discount = 1.0;
  int t = 1;
  for (; t < rollout_length && !result.terminated; ++t) {
    drawNoise(*policy, &noise_rng, &noise_);
    policy->act(env->observation(), noise_, branch_distribution_, branch_action_);
    result = env->step(branch_action_);
    discount *= settings_.gamma;
    q += discount * result.reward;
  }
  *steps += static_cast<std::uint64_t>(t);
  return q;
}

std::uint64_t VineSampler::evaluateActions(const SimSnapshot& state,
                                           const Eigen::Ref<const Eigen::MatrixXd>& actions,
                                           std::uint64_t crn_seed, int rollout_length,
                                           StochasticPolicy* policy, Eigen::VectorXd* q) {
  checkPolicyFits(*policy, *environment_);
  if (actions.rows() != policy->actionSize()) {
    throw std::invalid_argument("vine: actions have " + std::to_string(actions.rows()) +
                                " rows, the policy's action size is " +
                                std::to_string(policy->actionSize()));
  }
  if (rollout_length < 1) {
    throw std::invalid_argument("vine: rollout length must be >= 1, got " +
                                std::to_string(rollout_length));
  }
  noise_.resize(policy->noiseSize());
  branch_distribution_.resize(policy->distributionSize());
  branch_action_.resize(policy->actionSize());
  q->resize(actions.cols());
  const Rng common(crn_seed, 0);
  std::uint64_t steps = 0;
  for (Eigen::Index k = 0; k < actions.cols(); ++k) {
    environment_->restore(state);
    (*q)[k] = branchReturn(actions.col(k), common, rollout_length, policy, &steps);
  }
  return steps;
}

std::uint64_t VineSampler::rolloutFromState(const SimSnapshot& state, int actions_per_state,
                                            int rollout_length, std::uint64_t seed,
                                            StochasticPolicy* policy, Eigen::MatrixXd* actions,
                                            Eigen::VectorXd* q) {
  checkPolicyFits(*policy, *environment_);
  checkActionsPerState(actions_per_state);
  environment_->restore(state);
  Rng rng(seed, 0);
  noise_.resize(policy->noiseSize());
  branch_distribution_.resize(policy->distributionSize());
  branch_action_.resize(policy->actionSize());
  // The distribution at the state; the action drawn alongside is not used.
  noise_.setZero();
  policy->act(environment_->observation(), noise_, branch_distribution_, branch_action_);
  actions->resize(policy->actionSize(), actions_per_state);
  proposeActions(branch_distribution_, actions_per_state, policy, &rng, *actions);
  return evaluateActions(state, *actions, rng.next(), rollout_length, policy, q);
}

void VineSampler::sample(StochasticPolicy* policy, ExperienceBatch* batch) {
  checkPolicyFits(*policy, *environment_);
  const VineSettings& s = settings_;
  const int num_states = numStates();
  const int trunk_steps = s.num_trunks * s.trunk_length;
  const int k_actions = s.actions_per_state;
  noise_.resize(policy->noiseSize());
  branch_distribution_.resize(policy->distributionSize());
  branch_action_.resize(policy->actionSize());

  // Rollout set: num_states of the trunk_steps columns, uniformly without replacement
  // (selection sampling, Knuth's algorithm S), known before the trunks run so that only
  // the chosen states are snapshotted.
  rollout_set_.resize(static_cast<std::size_t>(num_states));
  states_.resize(static_cast<std::size_t>(num_states));
  int chosen = 0;
  for (int t = 0; t < trunk_steps && chosen < num_states; ++t) {
    if (choice_rng_.uniform() * (trunk_steps - t) < num_states - chosen) {
      rollout_set_[static_cast<std::size_t>(chosen++)] = t;
    }
  }

  PathBatch* paths = &batch->paths;
  preparePathBatch(*policy, trunk_steps, paths);
  // The previous batch's branches left the environment elsewhere.
  if (episode_.in_progress) environment_->restore(trunk_end_);
  std::size_t next = 0;
  const auto snapshot_chosen = [&](int column) {
    if (next < rollout_set_.size() && rollout_set_[next] == column) {
      environment_->snapshot(&states_[next++]);
    }
  };
  for (int trunk = 0; trunk < s.num_trunks; ++trunk) {
    if (!s.continue_episodes) episode_.in_progress = false;
    runPath(environment_, policy, &trunk_rng_, &noise_, trunk * s.trunk_length, s.trunk_length,
            paths, &episode_, snapshot_chosen);
  }
  if (episode_.in_progress) environment_->snapshot(&trunk_end_);
  finishPathBatch(paths);

  VineBatch* vine = &batch->vine;
  vine->actions_per_state = k_actions;
  vine->observations.resize(policy->observationSize(), num_states);
  vine->distributions.resize(policy->distributionSize(), num_states);
  vine->actions.resize(policy->actionSize(), static_cast<Eigen::Index>(num_states) * k_actions);
  vine->q.resize(static_cast<Eigen::Index>(num_states) * k_actions);
  for (int n = 0; n < num_states; ++n) {
    const int column = rollout_set_[static_cast<std::size_t>(n)];
    vine->observations.col(n) = paths->observations.col(column);
    vine->distributions.col(n) = paths->distributions.col(column);
    auto actions = vine->actions.middleCols(static_cast<Eigen::Index>(n) * k_actions, k_actions);
    proposeActions(vine->distributions.col(n), k_actions, policy, &choice_rng_, actions);
    const Rng common(choice_rng_.next(), 0);
    for (int k = 0; k < k_actions; ++k) {
      environment_->restore(states_[static_cast<std::size_t>(n)]);
      vine->q[static_cast<Eigen::Index>(n) * k_actions + k] =
          branchReturn(actions.col(k), common, s.rollout_length, policy, &paths->simulator_steps);
    }
  }
}

}  // namespace trpo_ros
