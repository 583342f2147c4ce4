// Environment::bindModel: the task's names (joints, base, bodies, geoms, actuators) bound
// to the model's ids and addresses once, with an error naming the file, the key and the
// model's valid names for anything that does not fit.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "model_loading.h"
#include "trpo_ros/sim/environment.h"

namespace trpo_ros {

namespace {

// Refuses an actuator whose control is not an effort: trpo_ros commands efforts (effort
// mode: effort = gear x gain x control) or runs its own PD law through the actuator
// (position mode), so an actuator must be a motor: no activation dynamics, a fixed
// non-zero gain, no bias, and a force range that does not cut the control range.
// Effort mode also needs a control range: it is the policy's action bound.
template <class Fail>
void checkEffortActuator(const mjModel* model, int a, const std::string& name, const std::string& joint,
                         bool position_mode, const Fail& fail, const std::string& key) {
  const mjtNum* gain = model->actuator_gainprm + mjNGAIN * a;
  const mjtNum* bias = model->actuator_biasprm + mjNBIAS * a;
  const std::string actuator = "actuator '" + name + "'";
  std::ostringstream motor;  // the element to write instead
  motor << "<motor name=\"" << name << "\" joint=\"" << joint
        << "\" gear=\"PEAK_EFFORT\" ctrllimited=\"true\" ctrlrange=\"-1 1\"/> (PEAK_EFFORT in N m or N)";
  const std::string use_motor = "replace it with " + motor.str();
  if (model->actuator_dyntype[a] != mjDYN_NONE) {
    fail(key, actuator + " has activation dynamics (dyntype " + std::to_string(model->actuator_dyntype[a]) +
                  ": integrator, filter or muscle), so its control is not an effort; " + use_motor);
  }
  if (model->actuator_biastype[a] == mjBIAS_AFFINE && gain[0] > 0.0 && bias[0] == 0.0) {
    std::ostringstream kp;
    kp << gain[0];
    if (bias[1] == -gain[0] && bias[2] == 0.0) {
      fail(key, actuator + " is a position servo (<position kp=\"" + kp.str() +
                    "\">): its control is a joint target, not an effort; " + use_motor +
                    " and train position targets with action.mode: position and, for it, stiffness: " +
                    kp.str() + " (N m/rad or N/m) and damping (config/tasks.md)");
    }
    if (bias[1] == 0.0 && bias[2] == -gain[0]) {
      fail(key, actuator + " is a velocity servo (<velocity kv=\"" + kp.str() +
                    "\">): its control is a joint velocity, not an effort; " + use_motor +
                    " (action.mode: position with stiffness 0 and damping " + kp.str() +
                    " gives its damping)");
    }
  }
  if (model->actuator_gaintype[a] != mjGAIN_FIXED || model->actuator_biastype[a] != mjBIAS_NONE) {
    fail(key, actuator + " has a gain or bias that is not a motor's (gaintype " +
                  std::to_string(model->actuator_gaintype[a]) + ", biastype " +
                  std::to_string(model->actuator_biastype[a]) +
                  "; a motor's force is gain x control with no bias): " + use_motor);
  }
  if (!(std::isfinite(gain[0]) && gain[0] != 0.0 && model->actuator_gear[6 * a] != 0.0)) {
    fail(key, actuator + " applies no effort (gear x gain is 0): " + use_motor);
  }
  const bool limited = model->actuator_ctrllimited[a];
  if (!limited && !position_mode) {
    fail(key, actuator + " has no control range (ctrllimited=\"false\"), and in effort mode the "
                  "control range is the policy's action bound: give it ctrllimited=\"true\" "
                  "ctrlrange=\"low high\" in the model, or train it with action.mode: position, "
                  "whose action bound is [-1, 1] and whose PD torques need no limit");
  }
  if (model->actuator_forcelimited[a] && limited) {
    const double low = gain[0] * model->actuator_ctrlrange[2 * a];
    const double high = gain[0] * model->actuator_ctrlrange[2 * a + 1];
    const double force_low = model->actuator_forcerange[2 * a];
    const double force_high = model->actuator_forcerange[2 * a + 1];
    if (std::min(low, high) < force_low || std::max(low, high) > force_high) {
      fail(key, actuator + "'s forcerange cuts its control range (gain x ctrlrange exceeds "
                    "forcerange), so the effort on /command would not be the one simulated: "
                    "narrow ctrlrange to forcerange / gain, or remove forcelimited");
    }
  }
  if (model->actuator_forcelimited[a] && !limited) {
    fail(key, actuator + " has a force range but no control range: give it ctrllimited=\"true\" "
                  "and ctrlrange = forcerange / gain instead, so that the PD torque is clamped "
                  "where the controller knows it");
  }
}

}  // namespace

void Environment::bindModel() {
  const std::string file = "task file '" + task_.source_file + "': ";
  const auto fail = [&](const std::string& key, const std::string& problem) {
    throw TaskFileError(file + key + ": " + problem);
  };
  std::vector<std::string> free_joints;
  for (int j = 0; j < model_->njnt; ++j) {
    const char* name = mj_id2name(model_, mjOBJ_JOINT, j);
    const int type = model_->jnt_type[j];
    if (type == mjJNT_HINGE || type == mjJNT_SLIDE) {
      if (name == nullptr || name[0] == '\0') {
        throw ModelError("model file '" + task_.model_file + "': " + jointTypeName(type) + " joint " +
                         std::to_string(j) + " has no name (joint states name every joint)");
      }
      joint_names_.emplace_back(name);
      joint_qpos_.push_back(model_->jnt_qposadr[j]);
      joint_dofs_.push_back(model_->jnt_dofadr[j]);
    } else {
      quaternion_qpos_.push_back(model_->jnt_qposadr[j] + (type == mjJNT_FREE ? 3 : 0));
      if (type == mjJNT_FREE) free_joints.emplace_back(name ? name : "");
    }
  }
  quaternion_scratch_.assign(4 * (quaternion_qpos_.size() + static_cast<std::size_t>(model_->nmocap)), 0.0);
  joint_positions_.resize(static_cast<Eigen::Index>(joint_names_.size()));
  joint_velocities_.resize(static_cast<Eigen::Index>(joint_names_.size()));
  const auto joint1 = [&](const std::string& name, const std::string& key) {
    const auto it = std::find(joint_names_.begin(), joint_names_.end(), name);
    if (it != joint_names_.end()) return static_cast<int>(it - joint_names_.begin());
    const int id = mj_name2id(model_, mjOBJ_JOINT, name.c_str());
    fail(key, "'" + name + "' is " +
                  (id >= 0 ? std::string("a ") + jointTypeName(model_->jnt_type[id]) +
                                 " joint, not a hinge or slide (use the base_* quantities for a free joint)"
                           : "not a joint of model '" + task_.model_file + "'") +
                  "; its hinge and slide joints: " + namesOrNone(joint_names_));
    return -1;
  };
  const auto body = [&](const std::string& name, const std::string& key) {
    const int id = mj_name2id(model_, mjOBJ_BODY, name.c_str());
    if (id <= 0) {
      std::vector<std::string> bodies = modelObjectNames(model_, mjOBJ_BODY, model_->nbody);
      bodies.erase(std::remove(bodies.begin(), bodies.end(), "world"), bodies.end());
      fail(key, "'" + name + "' is not a body of model '" + task_.model_file + "'; its bodies: " + namesOrNone(bodies));
    }
    return id;
  };

  // Joint references and units.
  for (const ObservationEntry& entry : task_.observation) {
    if (entry.quantity == Quantity::kJointPosition || entry.quantity == Quantity::kJointVelocity) {
      joint1(entry.name, entry.key);
    }
  }
  for (const HealthyBound& bound : task_.healthy) {
    if (bound.quantity != Quantity::kJointPosition && bound.quantity != Quantity::kJointVelocity) continue;
    const int index = joint1(bound.name, bound.key);
    if (bound.unit.empty()) continue;
    const bool slide = model_->jnt_type[mj_name2id(model_, mjOBJ_JOINT, bound.name.c_str())] == mjJNT_SLIDE;
    const bool length = bound.unit == "m" || bound.unit == "m/s";
    if (slide != length) {
      fail(bound.key, "unit '" + bound.unit + "' does not fit " + (slide ? "slide" : "hinge") +
                          " joint '" + joint_names_[static_cast<std::size_t>(index)] + "' (" +
                          (slide ? "m or m/s" : "rad, deg, rad/s or deg/s") + ")");
    }
  }
  binding_ = task_.bind(joint_names_);

  // The floating base.
  bool needs_base = !task_.base_joint.empty();
  for (const ObservationEntry& entry : task_.observation) needs_base |= isBaseQuantity(entry.quantity);
  for (const HealthyBound& bound : task_.healthy) needs_base |= isBaseQuantity(bound.quantity);
  if (needs_base) {
    std::string base = task_.base_joint;
    if (base.empty()) {
      if (free_joints.size() != 1) {
        fail("base_joint", "base quantities need the free joint of the base; model '" +
                               task_.model_file + "' has " + std::to_string(free_joints.size()) +
                               " free joints (" + namesOrNone(free_joints) + ")" +
                               (free_joints.empty() ? "" : ": name one as base_joint"));
      }
      base = free_joints.front();
    }
    const int id = mj_name2id(model_, mjOBJ_JOINT, base.c_str());
    if (id < 0 || model_->jnt_type[id] != mjJNT_FREE) {
      fail("base_joint", "'" + base + "' is not a free joint of model '" + task_.model_file +
                             "'; its free joints: " + namesOrNone(free_joints));
    }
    base_joint_ = id;
    base_qpos_ = model_->jnt_qposadr[id];
    base_dof_ = model_->jnt_dofadr[id];
  }

  // Contact forces the observation reads.
  for (const std::string& name : task_.contact_bodies) {
    std::string key = "observation";
    for (const ObservationEntry& entry : task_.observation) {
      if (entry.quantity == Quantity::kContactForce && entry.name == name) {
        key = entry.key;
        break;
      }
    }
    contact_body_ids_.push_back(body(name, key));
  }
  contact_forces_.assign(3 * contact_body_ids_.size(), 0.0);

  // Reward terms.
  const std::size_t terms = task_.reward_terms.size();
  term_source_.assign(terms, -1);
  term_ids_.assign(terms, {});
  term_values_.assign(terms, 0.0);
  term_before_.assign(terms, 0.0);
  for (std::size_t t = 0; t < terms; ++t) {
    const RewardTerm& term = task_.reward_terms[t];
    if (term.kind == RewardKind::kForwardVelocity) {
      if (!term.joint.empty()) {
        term_source_[t] = joint_qpos_[static_cast<std::size_t>(joint1(term.joint, term.key + ".joint"))];
      } else {
        term_source_[t] = body(term.body, term.key + ".body");
        reads_body_positions_ = true;
      }
    } else if (term.kind == RewardKind::kContactCost) {
      for (std::size_t i = 0; i < term.names.size(); ++i) {
        term_ids_[t].push_back(body(term.names[i], term.key + ".bodies[" + std::to_string(i) + "]"));
      }
    } else if (term.kind == RewardKind::kFootImpact) {
      watches_impacts_ = true;
      for (std::size_t i = 0; i < term.names.size(); ++i) {
        const int id = mj_name2id(model_, mjOBJ_GEOM, term.names[i].c_str());
        if (id < 0) {
          fail(term.key + ".geoms[" + std::to_string(i) + "]",
               "'" + term.names[i] + "' is not a geom of model '" + task_.model_file +
                   "'; its named geoms: " + namesOrNone(modelObjectNames(model_, mjOBJ_GEOM, model_->ngeom)));
        }
        term_ids_[t].push_back(id);
      }
    }
  }
  double mass = 0.0;
  for (int b = 1; b < model_->nbody; ++b) mass += model_->body_mass[b];
  const double gravity = mju_norm3(model_->opt.gravity);
  weight_ = mass * gravity;
  if (watches_impacts_ && !(weight_ > 0.0)) {
    fail("reward", "foot_impact needs a robot with weight (mass and gravity)");
  }

  // Actuators: the task's, in the model's order.
  const std::vector<std::string> model_actuators = modelObjectNames(model_, mjOBJ_ACTUATOR, model_->nu);
  if (model_actuators != task_.actuators || model_->nu != task_.controlSize()) {
    for (std::size_t a = 0; a < task_.actuators.size(); ++a) {
      if (std::find(model_actuators.begin(), model_actuators.end(), task_.actuators[a]) ==
          model_actuators.end()) {
        fail("action.actuators[" + std::to_string(a) + "]",
             "'" + task_.actuators[a] + "' is not an actuator of model '" + task_.model_file +
                 "'; its actuators: " + namesOrNone(model_actuators));
      }
    }
    fail("action.actuators", "must list every actuator of model '" + task_.model_file +
                                 "' once, in the model's order: " + namesOrNone(model_actuators));
  }
  const int nu = model_->nu;
  actuator_low_.resize(nu);
  actuator_high_.resize(nu);
  actuator_gear_.resize(nu);
  const bool position_mode = task_.action_mode == ActionMode::kPosition;
  for (int a = 0; a < nu; ++a) {
    const std::string key = "action.actuators[" + std::to_string(a) + "]";
    const std::string& name = task_.actuators[static_cast<std::size_t>(a)];
    if (model_->actuator_trntype[a] != mjTRN_JOINT) fail(key, "actuator '" + name + "' does not drive a joint");
    const char* joint = mj_id2name(model_, mjOBJ_JOINT, model_->actuator_trnid[2 * a]);
    actuator_joints_.emplace_back(joint ? joint : "");
    checkEffortActuator(model_, a, name, joint ? joint : "", position_mode, fail, key);
    // An effort actuator: force = gain x control, effort = gear x force.
    actuator_gear_[a] = model_->actuator_gear[6 * a] * model_->actuator_gainprm[mjNGAIN * a];
    const bool limited = model_->actuator_ctrllimited[a];
    actuator_low_[a] = limited ? model_->actuator_ctrlrange[2 * a] : -INFINITY;
    actuator_high_[a] = limited ? model_->actuator_ctrlrange[2 * a + 1] : INFINITY;
  }
  if (task_.action_mode == ActionMode::kPosition) {
    for (int a = 0; a < nu; ++a) {
      const int joint = model_->actuator_trnid[2 * a];
      const int type = model_->jnt_type[joint];
      if (type != mjJNT_HINGE && type != mjJNT_SLIDE) {
        fail("action.actuators[" + std::to_string(a) + "]",
             "position mode needs actuators on hinge or slide joints; '" +
                 task_.actuators[static_cast<std::size_t>(a)] + "' drives a " + jointTypeName(type) + " joint");
      }
      pd_qpos_.push_back(model_->jnt_qposadr[joint]);
      pd_dof_.push_back(model_->jnt_dofadr[joint]);
      pd_gear_.push_back(actuator_gear_[a]);
    }
    position_targets_ = positionMapping(task_.pd);
    targets_ = position_targets_.offset;
    control_low_ = Eigen::VectorXd::Constant(nu, -1.0);
    control_high_ = Eigen::VectorXd::Constant(nu, 1.0);
  } else {
    control_low_ = actuator_low_;
    control_high_ = actuator_high_;
  }
}

}  // namespace trpo_ros
