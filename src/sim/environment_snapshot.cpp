// Environment::snapshot and restore (sim_state.h): every field checked before anything
// changes, the state kept as saved to the last bit (MuJoCo's stages would renormalise the
// quaternions in place: runKeepingQuaternions keeps them).
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "trpo_ros/sim/environment.h"

namespace trpo_ros {

namespace {

void checkField(const char* field, const std::vector<double>& values, int expected,
                const char* what) {
  if (static_cast<int>(values.size()) != expected) {
    std::ostringstream message;
    message << "SimState." << field << ": " << values.size() << " entries, the model has "
            << expected << " (" << what << ")";
    throw std::invalid_argument(message.str());
  }
  checkFiniteEntries(field, values);
}

void copyOut(const mjtNum* source, int count, std::vector<double>* target) {
  target->assign(source, source + count);
}

}  // namespace

SimSnapshot Environment::snapshot() const {
  SimSnapshot state;
  snapshot(&state);
  return state;
}

void Environment::snapshot(SimSnapshot* state) const {
  state->task = task_.name;
  state->time = data_->time;
  copyOut(data_->qpos, model_->nq, &state->qpos);
  copyOut(data_->qvel, model_->nv, &state->qvel);
  copyOut(data_->act, model_->na, &state->act);
  copyOut(data_->ctrl, model_->nu, &state->ctrl);
  copyOut(data_->qacc_warmstart, model_->nv, &state->qacc_warmstart);
  copyOut(data_->mocap_pos, 3 * model_->nmocap, &state->mocap_pos);
  copyOut(data_->mocap_quat, 4 * model_->nmocap, &state->mocap_quat);
  state->rng_state.assign(rng_.state().begin(), rng_.state().end());
  state->episode_step = static_cast<std::uint32_t>(episode_step_);
  if (!robust_) {
    for (std::vector<double>* field : {&state->observation, &state->randomization, &state->queued_commands,
                                       &state->pd_targets, &state->observation_history, &state->last_action,
                                       &state->push_force, &state->delayed_readings}) {
      field->clear();
    }
    state->action_delay_steps = 0;
    state->observation_delay_steps = 0;
    state->command_due_steps.clear();
    state->push_next.clear();
    state->push_remaining.clear();
    return;
  }
  state->observation.assign(observation_.data(), observation_.data() + observation_.size());
  state->randomization = randomization_.draws();
  delay_.saveState(&state->action_delay_steps, &state->queued_commands, &state->command_due_steps);
  observation_delay_.saveState(&state->observation_delay_steps, &state->delayed_readings);
  if (task_.action_mode == ActionMode::kPosition) {
    state->pd_targets.assign(targets_.data(), targets_.data() + targets_.size());
  } else {
    state->pd_targets.clear();
  }
  history_.saveState(&state->observation_history, &state->last_action);
  pushes_.saveState(&state->push_next, &state->push_remaining, &state->push_force);
}

void Environment::restore(const SimSnapshot& state) {
  if (state.task != task_.name) {
    throw std::invalid_argument("SimState.task: '" + state.task + "', this environment runs '" +
                                task_.name + "'");
  }
  if (!std::isfinite(state.time)) throw std::invalid_argument("SimState.time: not finite");
  checkField("qpos", state.qpos, model_->nq, "nq");
  for (const int adr : quaternion_qpos_) {
    const double norm = Eigen::Map<const Eigen::Vector4d>(state.qpos.data() + adr).norm();
    if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
      std::ostringstream message;
      message << "SimState.qpos[" << adr << ".." << adr + 3 << "]: a joint's orientation quaternion of norm "
              << norm << ", not 1";
      throw std::invalid_argument(message.str());
    }
  }
  checkField("qvel", state.qvel, model_->nv, "nv");
  checkField("act", state.act, model_->na, "na");
  checkField("ctrl", state.ctrl, model_->nu, "nu");
  checkField("qacc_warmstart", state.qacc_warmstart, model_->nv, "nv");
  checkField("mocap_pos", state.mocap_pos, 3 * model_->nmocap, "3 * nmocap");
  checkField("mocap_quat", state.mocap_quat, 4 * model_->nmocap, "4 * nmocap");
  if (state.rng_state.size() != Rng::kStateWords) {
    throw std::invalid_argument("SimState.rng_state: " + std::to_string(state.rng_state.size()) +
                                " words, expected " + std::to_string(Rng::kStateWords));
  }
  Rng::State words;
  std::copy(state.rng_state.begin(), state.rng_state.end(), words.begin());
  Rng rng;
  try {
    rng.setState(words);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("SimState.rng_state: ") + e.what());
  }
  if (state.episode_step > static_cast<std::uint32_t>(task_.episode_limit)) {
    throw std::invalid_argument("SimState.episode_step: " + std::to_string(state.episode_step) +
                                " exceeds the episode limit " + std::to_string(task_.episode_limit));
  }
  // Sim-to-real state: checked on copies, committed with the rest.
  const std::int64_t now = static_cast<std::int64_t>(state.episode_step) * task_.frame_skip;
  CommandDelay delay = delay_;
  ObservationDelay observation_delay = observation_delay_;
  PushSchedule pushes = pushes_;
  ObservationHistory history = history_;
  if (robust_) {
    checkField("observation", state.observation, task_.observationSize(), "the task's observation");
    randomization_.check(state.randomization);
    delay.restoreState(state.action_delay_steps, state.queued_commands, state.command_due_steps, now);
    observation_delay.restoreState(state.observation_delay_steps, state.delayed_readings);
    if (task_.action_mode == ActionMode::kPosition) {
      checkField("pd_targets", state.pd_targets, model_->nu, "nu, position mode");
    } else if (!state.pd_targets.empty()) {
      throw std::invalid_argument("SimState.pd_targets: set, but the task is in effort mode");
    }
    history.restoreState(state.observation_history, state.last_action);
    pushes.restoreState(state.push_next, state.push_remaining, state.push_force, now);
  } else {
    const std::pair<const char*, bool> fields[] = {
        {"observation", !state.observation.empty()},
        {"randomization", !state.randomization.empty()},
        {"action_delay_steps", state.action_delay_steps != 0},
        {"queued_commands", !state.queued_commands.empty()},
        {"command_due_steps", !state.command_due_steps.empty()},
        {"pd_targets", !state.pd_targets.empty()},
        {"observation_history", !state.observation_history.empty()},
        {"last_action", !state.last_action.empty()},
        {"push_next", !state.push_next.empty()},
        {"push_remaining", !state.push_remaining.empty()},
        {"push_force", !state.push_force.empty()},
        {"observation_delay_steps", state.observation_delay_steps != 0},
        {"delayed_readings", !state.delayed_readings.empty()}};
    for (const auto& field : fields) {
      if (field.second) {
        throw std::invalid_argument(std::string("SimState.") + field.first + ": set, but task '" + task_.name +
                                    "' has no sim-to-real terms or observation memory");
      }
    }
  }
  // The drawn model first: mj_setConst works in data_, which is overwritten next.
  if (robust_) randomization_.apply(state.randomization, model_, data_);

  data_->time = state.time;
  std::copy(state.qpos.begin(), state.qpos.end(), data_->qpos);
  std::copy(state.qvel.begin(), state.qvel.end(), data_->qvel);
  std::copy(state.act.begin(), state.act.end(), data_->act);
  std::copy(state.ctrl.begin(), state.ctrl.end(), data_->ctrl);
  std::copy(state.qacc_warmstart.begin(), state.qacc_warmstart.end(), data_->qacc_warmstart);
  std::copy(state.mocap_pos.begin(), state.mocap_pos.end(), data_->mocap_pos);
  std::copy(state.mocap_quat.begin(), state.mocap_quat.end(), data_->mocap_quat);
  // Inputs this class never sets, cleared so that nothing from before the restore acts.
  mju_zero(data_->qfrc_applied, model_->nv);
  mju_zero(data_->xfrc_applied, 6 * model_->nbody);
  rng_ = rng;
  episode_step_ = static_cast<int>(state.episode_step);
  if (robust_) {
    delay_ = std::move(delay);
    observation_delay_ = std::move(observation_delay);
    pushes_ = std::move(pushes);
    history_ = std::move(history);
    pushes_.write(data_);
    if (task_.action_mode == ActionMode::kPosition) {
      for (int a = 0; a < model_->nu; ++a) targets_[a] = state.pd_targets[static_cast<std::size_t>(a)];
    }
  }
  // mj_forward makes the derived quantities (positions, contacts) consistent, but it also
  // overwrites the warm start with the new qacc; the next mj_step must see the saved one.
  runKeepingQuaternions(mj_forward);
  std::copy(state.qacc_warmstart.begin(), state.qacc_warmstart.end(), data_->qacc_warmstart);
  if (!robust_) {
    updateObservation();
    return;
  }
  // The observation as it was given: its noise was drawn once, its memory already holds it.
  updateInputs();
  task_.observe(binding_, inputs_, clean_observation_);
  inputs_.observation = clean_observation_.data();
  std::copy(state.observation.begin(), state.observation.end(), observation_.data());
}

void Environment::updateBodyPoses() { runKeepingQuaternions(mj_kinematics); }

void Environment::runKeepingQuaternions(void (*stage)(const mjModel_*, mjData_*)) {
  double* saved = quaternion_scratch_.data();
  for (const int adr : quaternion_qpos_) saved = std::copy_n(data_->qpos + adr, 4, saved);
  std::copy_n(data_->mocap_quat, 4 * model_->nmocap, saved);
  stage(model_, data_);
  const double* from = quaternion_scratch_.data();
  for (const int adr : quaternion_qpos_) {
    std::copy_n(from, 4, data_->qpos + adr);
    from += 4;
  }
  std::copy_n(from, 4 * model_->nmocap, data_->mocap_quat);
}

}  // namespace trpo_ros
