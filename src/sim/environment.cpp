#include "trpo_ros/sim/environment.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace trpo_ros {

namespace {

std::string modelPath(const EnvironmentSettings& settings, const Task& task) {
  if (!settings.model_file.empty()) return settings.model_file;
  if (settings.model_directory.empty()) {
    throw std::invalid_argument(
        "EnvironmentSettings: neither model_file nor model_directory is set (task '" +
        settings.task + "' needs " + task.robot + ".xml)");
  }
  return settings.model_directory + "/" + task.robot + ".xml";
}

const char* jointTypeName(int type) {
  switch (type) {
    case mjJNT_FREE: return "free";
    case mjJNT_BALL: return "ball";
    case mjJNT_SLIDE: return "slide";
    case mjJNT_HINGE: return "hinge";
    default: return "unknown";
  }
}

bool allFinite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

void checkField(const char* field, const std::vector<double>& values, int expected,
                const char* what) {
  if (static_cast<int>(values.size()) != expected) {
    std::ostringstream message;
    message << "SimState." << field << ": " << values.size() << " entries, the model has "
            << expected << " (" << what << ")";
    throw std::invalid_argument(message.str());
  }
  if (!allFinite(values)) {
    throw std::invalid_argument(std::string("SimState.") + field + ": non-finite entry");
  }
}

void copyOut(const mjtNum* source, int count, std::vector<double>* target) {
  target->assign(source, source + count);
}

}  // namespace

Environment::Environment(const EnvironmentSettings& settings)
    : task_(makeTask(settings.task)),
      model_file_(modelPath(settings, task_)),
      rng_(settings.seed, settings.stream) {
  load();
  try {
    checkModelFitsTask();
  } catch (...) {
    mj_deleteData(data_);
    mj_deleteModel(model_);
    throw;
  }
  observation_.resize(task_.observationSize());
  action_control_.resize(task_.controlSize());
  dt_ = task_.frame_skip * model_->opt.timestep;
  reset();
}

Environment::~Environment() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

void Environment::load() {
  {
    std::ifstream probe(model_file_);
    if (!probe) {
      throw ModelError("model file '" + model_file_ + "' (task '" + task_.name +
                       "'): cannot be read: " + std::strerror(errno));
    }
  }
  char error[1024] = "";
  model_ = mj_loadXML(model_file_.c_str(), nullptr, error, sizeof(error));
  if (model_ == nullptr) {
    throw ModelError("model file '" + model_file_ + "' (task '" + task_.name +
                     "'): MuJoCo cannot load it: " + error);
  }
  data_ = mj_makeData(model_);
}

void Environment::checkModelFitsTask() {
  const std::string where = "model file '" + model_file_ + "' does not fit task '" + task_.name + "': ";
  for (int j = 0; j < model_->njnt; ++j) {
    const char* name = mj_id2name(model_, mjOBJ_JOINT, j);
    const int type = model_->jnt_type[j];
    if (name == nullptr) {
      throw ModelError(where + "joint " + std::to_string(j) + " has no name");
    }
    if (type != mjJNT_HINGE && type != mjJNT_SLIDE) {
      throw ModelError(where + "joint '" + name + "' is a " + jointTypeName(type) +
                       " joint; tasks need 1-DOF hinge or slide joints");
    }
    // 1-DOF joints in tree order: joint j owns qpos[j] and qvel[j].
    if (model_->jnt_qposadr[j] != j || model_->jnt_dofadr[j] != j) {
      throw ModelError(where + "joint '" + name + "' does not own qpos[" + std::to_string(j) + "]");
    }
    joint_names_.emplace_back(name);
  }
  try {
    binding_ = task_.bind(joint_names_);
  } catch (const std::invalid_argument& e) {
    throw ModelError(where + e.what());
  }

  const int nu = model_->nu;
  if (nu != task_.controlSize()) {
    std::ostringstream message;
    message << where << "the model has " << nu << " actuators, the task needs "
            << task_.controlSize() << " (";
    for (std::size_t i = 0; i < task_.actuators.size(); ++i) {
      message << (i ? ", " : "") << task_.actuators[i];
    }
    message << ")";
    throw ModelError(message.str());
  }
  control_low_.resize(nu);
  control_high_.resize(nu);
  for (int a = 0; a < nu; ++a) {
    const char* name = mj_id2name(model_, mjOBJ_ACTUATOR, a);
    const std::string& expected = task_.actuators[static_cast<std::size_t>(a)];
    if (name == nullptr || expected != name) {
      throw ModelError(where + "actuator " + std::to_string(a) + " is '" +
                       (name ? name : "(unnamed)") + "', the task needs '" + expected + "' there");
    }
    if (model_->actuator_trntype[a] != mjTRN_JOINT) {
      throw ModelError(where + "actuator '" + expected + "' does not drive a joint");
    }
    const bool limited = model_->actuator_ctrllimited[a];
    control_low_[a] = limited ? model_->actuator_ctrlrange[2 * a] : -INFINITY;
    control_high_[a] = limited ? model_->actuator_ctrlrange[2 * a + 1] : INFINITY;
  }

  for (const std::string& geom : task_.impact_geoms) {
    const int id = mj_name2id(model_, mjOBJ_GEOM, geom.c_str());
    if (id < 0) throw ModelError(where + "impact geom '" + geom + "' is not in the model");
    impact_geom_ids_.push_back(id);
  }
  double mass = 0.0;
  for (int b = 1; b < model_->nbody; ++b) mass += model_->body_mass[b];
  const double gravity = std::sqrt(model_->opt.gravity[0] * model_->opt.gravity[0] +
                                   model_->opt.gravity[1] * model_->opt.gravity[1] +
                                   model_->opt.gravity[2] * model_->opt.gravity[2]);
  weight_ = mass * gravity;
  if (!impact_geom_ids_.empty() && !(weight_ > 0.0)) {
    throw ModelError(where + "the impact penalty needs a robot with weight (mass and gravity)");
  }
}

void Environment::reset() {
  mj_resetData(model_, data_);
  const double s = task_.reset_noise;
  for (int i = 0; i < model_->nq; ++i) data_->qpos[i] = model_->qpos0[i] + rng_.uniform(-s, s);
  for (int i = 0; i < model_->nv; ++i) data_->qvel[i] = rng_.uniform(-s, s);
  mj_forward(model_, data_);
  episode_step_ = 0;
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
  for (int a = 0; a < model_->nu; ++a) {
    data_->ctrl[a] = std::clamp(control[a], control_low_[a], control_high_[a]);
  }
  const double x_before = binding_.forward >= 0 ? data_->qpos[binding_.forward] : 0.0;
  double impact = 0.0;
  for (int k = 0; k < task_.frame_skip; ++k) {
    mj_step(model_, data_);
    if (!impact_geom_ids_.empty()) impact += impactNow();
  }
  impact /= task_.frame_skip;
  ++episode_step_;
  updateObservation();

  StepResult result;
  result.terminated = isTerminal();
  result.truncated = !result.terminated && episode_step_ >= task_.episode_limit;
  const double x_after = binding_.forward >= 0 ? data_->qpos[binding_.forward] : 0.0;
  result.reward =
      task_.reward((x_after - x_before) / dt_, this->control(), result.terminated, impact);
  return result;
}

double Environment::impactNow() const {
  mjtNum force[6];
  double penalty = 0.0;
  for (const int geom : impact_geom_ids_) {
    double normal = 0.0;
    for (int c = 0; c < data_->ncon; ++c) {
      const mjContact& contact = data_->contact[c];
      if (contact.geom1 != geom && contact.geom2 != geom) continue;
      mj_contactForce(model_, data_, c, force);
      normal += force[0];
    }
    const double excess = std::max(0.0, normal / weight_ - 1.0);
    penalty += excess * excess;
  }
  return penalty;
}

void Environment::updateObservation() {
  task_.observe(binding_, jointPositions(), jointVelocities(), observation_);
}

bool Environment::isTerminal() const {
  return task_.terminated(binding_, jointPositions(), jointVelocities());
}

double Environment::time() const { return data_->time; }

Eigen::Map<const Eigen::VectorXd> Environment::jointPositions() const {
  return Eigen::Map<const Eigen::VectorXd>(data_->qpos, model_->nq);
}

Eigen::Map<const Eigen::VectorXd> Environment::jointVelocities() const {
  return Eigen::Map<const Eigen::VectorXd>(data_->qvel, model_->nv);
}

Eigen::Map<const Eigen::VectorXd> Environment::control() const {
  return Eigen::Map<const Eigen::VectorXd>(data_->ctrl, model_->nu);
}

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
}

void Environment::restore(const SimSnapshot& state) {
  if (state.task != task_.name) {
    throw std::invalid_argument("SimState.task: '" + state.task + "', this environment runs '" +
                                task_.name + "'");
  }
  if (!std::isfinite(state.time)) throw std::invalid_argument("SimState.time: not finite");
  checkField("qpos", state.qpos, model_->nq, "nq");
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
  // mj_forward makes the derived quantities (positions, contacts) consistent, but it also
  // overwrites the warm start with the new qacc; the next mj_step must see the saved one.
  mj_forward(model_, data_);
  std::copy(state.qacc_warmstart.begin(), state.qacc_warmstart.end(), data_->qacc_warmstart);
  updateObservation();
}

}  // namespace trpo_ros
