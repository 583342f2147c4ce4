#include "trpo_ros/sim/environment.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <iterator>

#include "model_loading.h"
#include "trpo_ros/sim/base_orientation.h"

// The rest of Environment: environment_binding.cpp (the task's names bound to the model),
// environment_reward.cpp (reward terms, contact forces), environment_pd.cpp (commands and
// the PD law), environment_snapshot.cpp (snapshot and restore); model_loading.cpp.

namespace trpo_ros {

namespace {

/// The warnings mj_step counts when a bad number makes it reset mjData (the simulation
/// diverged).
constexpr mjtWarning kInstabilityWarnings[] = {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC};

}  // namespace

Environment::Environment(const EnvironmentSettings& settings)
    : task_(settings.task_definition ? *settings.task_definition
                                     : resolveTask(settings.task, settings.task_file, settings.task_directory)),
      rng_(settings.seed, settings.stream) {
  if (settings.nominal) task_.robustness = Robustness();
  model_ = loadTaskModel(task_);
  data_ = mj_makeData(model_);
  try {
    bindModel();
    robust_ = !task_.robustness.empty() || task_.hasObservationMemory();
    if (robust_) {
      randomization_ = DomainRandomization(task_, model_);
      sensor_noise_ = ObservationNoise(task_);
      delay_ = CommandDelay(task_.robustness.action_delay, model_->nu, model_->opt.timestep, task_.frame_skip);
      observation_delay_ = ObservationDelay(task_.robustness.observation_delay, task_.observationSize(),
                                            task_.frame_skip * model_->opt.timestep);
      pushes_ = PushSchedule(task_, model_);
      history_ = ObservationHistory(task_);
    }
  } catch (...) {
    mj_deleteData(data_);
    mj_deleteModel(model_);
    throw;
  }
  observation_.resize(task_.observationSize());
  clean_observation_.resize(task_.observationSize());
  noise_sample_.resize(task_.observationSize());
  command_.resize(task_.controlSize());
  due_command_.resize(task_.controlSize());
  action_control_.resize(task_.controlSize());
  noise_.resize(std::max(model_->nq, model_->nv));
  dt_ = task_.frame_skip * model_->opt.timestep;
  reset();
}

Environment::~Environment() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

void Environment::reset() {
  // The model first: mj_setConst (after mass terms) works in data_, which is reset next.
  if (robust_) randomization_.draw(&rng_, model_, data_);
  mj_resetData(model_, data_);
  const ResetNoise& p = task_.position_noise;
  const ResetNoise& v = task_.velocity_noise;
  if (p.distribution == NoiseDistribution::kUniform) {
    const double s = p.scale;
    for (int i = 0; i < model_->nq; ++i) data_->qpos[i] = model_->qpos0[i] + rng_.uniform(-s, s);
  } else {
    auto noise = noise_.head(model_->nq);
    rng_.fillNormal(noise);
    for (int i = 0; i < model_->nq; ++i) data_->qpos[i] = model_->qpos0[i] + p.scale * noise[i];
  }
  if (v.distribution == NoiseDistribution::kUniform) {
    const double s = v.scale;
    for (int i = 0; i < model_->nv; ++i) data_->qvel[i] = rng_.uniform(-s, s);
  } else {
    auto noise = noise_.head(model_->nv);
    rng_.fillNormal(noise);
    for (int i = 0; i < model_->nv; ++i) data_->qvel[i] = v.scale * noise[i];
  }
  for (const int adr : quaternion_qpos_) mju_normalize4(data_->qpos + adr);
  mj_forward(model_, data_);
  episode_step_ = 0;
  if (task_.action_mode == ActionMode::kPosition) {
    targets_ = position_targets_.offset;
  }
  if (robust_) {
    delay_.reset(&rng_);
    pushes_.reset(&rng_);
    observation_delay_.reset(&rng_);
    history_.clear();
  }
  updateObservation();
}

StepResult Environment::step(const Eigen::Ref<const Eigen::VectorXd>& action) {
  task_.controlFromAction(action, action_control_);
  return stepControl(action_control_);
}

StepResult Environment::stepControl(const Eigen::Ref<const Eigen::VectorXd>& control) {
  if (control.size() != model_->nu) {
    throw std::invalid_argument("Environment::stepControl: control has " +
                                std::to_string(control.size()) + " entries, the model has " +
                                std::to_string(model_->nu) + " actuators");
  }
  if (!control.allFinite()) {
    throw std::invalid_argument("Environment::stepControl: non-finite control");
  }
  const bool position = task_.action_mode == ActionMode::kPosition;
  // The clamped command (control_low/high are [-1, 1] in position mode): in effect now, or
  // after the episode's action delay.
  for (int a = 0; a < model_->nu; ++a) command_[a] = std::clamp(control[a], control_low_[a], control_high_[a]);
  if (history_.active()) history_.setLastCommand(command_);
  const std::int64_t first_substep = static_cast<std::int64_t>(episode_step_) * task_.frame_skip;
  if (delay_.enabled()) {
    delay_.give(first_substep, command_);
  } else {
    applyCommand(command_);
  }
  startRewardTerms();
  double impact = 0.0;
  double control_cost = 0.0;
  // A delayed command may change the controls within the step: |u|^2 is then averaged.
  const bool varying = position || delay_.enabled();
  bool diverged = false;
  for (int k = 0; k < task_.frame_skip && !diverged; ++k) {
    if (robust_) disturb(first_substep + k);
    if (position) applyPd();
    if (varying) control_cost += this->control().squaredNorm();
    for (mjtWarning w : kInstabilityWarnings) data_->warning[w].number = 0;
    mj_step(model_, data_);
    diverged = std::any_of(std::begin(kInstabilityWarnings), std::end(kInstabilityWarnings),
                           [this](mjtWarning w) { return data_->warning[w].number > 0; });
    if (watches_impacts_) impact += impactNow();
  }
  // The body positions of this state, not of the last substep's start, so that the
  // next step starts from them whether it follows this one or a restore of it.
  if (reads_body_positions_) updateBodyPoses();
  impact /= task_.frame_skip;
  // Effort mode applies one control for the whole step; position mode averages |u|^2.
  control_cost = varying ? control_cost / task_.frame_skip : this->control().squaredNorm();
  ++episode_step_;
  updateObservation();

  StepResult result;
  if (diverged) {
    ++divergences_;
    result.diverged = result.terminated = true;
    return result;
  }
  const bool unhealthy = task_.unhealthy(binding_, inputs_);
  result.terminated = unhealthy && task_.terminate_when_unhealthy;
  result.truncated = !result.terminated && episode_step_ >= task_.episode_limit;
  result.reward = rewardOfStep(control_cost, impact, unhealthy);
  return result;
}

void Environment::updateInputs() {
  for (std::size_t j = 0; j < joint_qpos_.size(); ++j) {
    joint_positions_[static_cast<Eigen::Index>(j)] = data_->qpos[joint_qpos_[j]];
    joint_velocities_[static_cast<Eigen::Index>(j)] = data_->qvel[joint_dofs_[j]];
  }
  inputs_.joint_positions = joint_positions_.data();
  inputs_.joint_velocities = joint_velocities_.data();
  if (base_qpos_ >= 0) {
    const mjtNum* position = data_->qpos + base_qpos_;
    const mjtNum* quaternion = position + 3;
    const mjtNum* velocity = data_->qvel + base_dof_;
    BaseRotation rotation;  // base to world
    setBaseOrientation(Eigen::Map<const Eigen::Vector4d>(quaternion), &inputs_, &rotation);
    inputs_.base_height = position[2];
    for (int i = 0; i < 4; ++i) inputs_.base_qpos_quaternion[i] = quaternion[i];
    // Free joint velocities: linear in the world frame (here turned into the base
    // frame), angular in the body frame.
    mju_mulMatTVec(inputs_.base_linear_velocity.data(), rotation.data(), velocity, 3, 3);
    for (int i = 0; i < 3; ++i) {
      inputs_.base_world_linear_velocity[i] = velocity[i];
      inputs_.base_angular_velocity[i] = velocity[3 + i];
    }
  }
  if (!contact_body_ids_.empty()) {
    contactForces(contact_body_ids_.data(), contact_body_ids_.size(), contact_forces_.data());
    inputs_.contact_forces = contact_forces_.data();
  }
}

void Environment::disturb(std::int64_t now) {
  if (delay_.enabled() && delay_.due(now, due_command_)) applyCommand(due_command_);
  if (!pushes_.empty()) pushes_.apply(now, &rng_, model_, data_);
}

void Environment::updateObservation() {
  updateInputs();
  if (!robust_) {
    task_.observe(binding_, inputs_, observation_);
    inputs_.observation = observation_.data();
    return;
  }
  // Bounds read the true state; the policy reads noisy sensors and its memory.
  task_.observe(binding_, inputs_, clean_observation_);
  inputs_.observation = clean_observation_.data();
  if (sensor_noise_.empty()) {
    observation_ = clean_observation_;
  } else {
    noise_sample_.setZero();
    sensor_noise_.draw(&rng_, noise_sample_);
    task_.observe(binding_, inputs_, noise_sample_, observation_);
  }
  if (observation_delay_.enabled()) observation_delay_.delay(observation_);
  if (history_.active()) history_.complete(observation_);
}

bool Environment::isTerminal() const { return task_.terminated(binding_, inputs_); }

double Environment::time() const { return data_->time; }

Eigen::Map<const Eigen::VectorXd> Environment::control() const {
  return Eigen::Map<const Eigen::VectorXd>(data_->ctrl, model_->nu);
}

}  // namespace trpo_ros
