#include "trpo_ros/sim/domain_randomization.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "trpo_ros/sim/task_file.h"

namespace trpo_ros {

namespace {

int dofCount(int joint_type) {
  switch (joint_type) {
    case mjJNT_FREE: return 6;
    case mjJNT_BALL: return 3;
    default: return 1;
  }
}

std::vector<std::string> modelNames(const mjModel* model, int type, int first, int count) {
  std::vector<std::string> names;
  for (int i = first; i < count; ++i) {
    const char* name = mj_id2name(model, type, i);
    if (name != nullptr && name[0] != '\0') names.emplace_back(name);
  }
  return names;
}

bool isBodyTerm(RandomizedQuantity q) {
  return q == RandomizedQuantity::kBodyMass || q == RandomizedQuantity::kBodyAddedMass ||
         q == RandomizedQuantity::kBodyComOffset;
}

int axesOf(const RandomizationTerm& term) {
  return term.quantity == RandomizedQuantity::kBodyComOffset ? 3 : 1;
}

}  // namespace

DomainRandomization::DomainRandomization(const Task& task, const mjModel* model) {
  const std::string file = "task file '" + task.source_file + "': ";
  const auto fail = [&](const std::string& key, const std::string& problem) {
    throw TaskFileError(file + key + ": " + problem);
  };
  stiffness_scale_.assign(static_cast<std::size_t>(model->nu), 1.0);
  damping_scale_.assign(static_cast<std::size_t>(model->nu), 1.0);
  for (const RandomizationTerm& term : task.robustness.randomization) {
    // A Task built in memory has not been through the file checks.
    if (!(term.low <= term.high) || !std::isfinite(term.low) || !std::isfinite(term.high)) {
      fail(term.key + ".range", "needs finite low <= high");
    }
    if (term.isScale() && !(term.low > 0.0)) fail(term.key + ".range", "a scale must be > 0");
    if (term.distribution == DrawDistribution::kLogUniform && !(term.low > 0.0)) {
      fail(term.key + ".distribution", "log_uniform needs a range above 0");
    }
    BoundTerm bound;
    bound.term = term;
    const RandomizedQuantity q = term.quantity;
    std::string elements;
    if (isBodyTerm(q)) {
      elements = "bodies";
      const std::vector<std::string> all = modelNames(model, mjOBJ_BODY, 1, model->nbody);
      if (term.names.empty()) {
        for (int b = 1; b < model->nbody; ++b) bound.ids.push_back(b);
      }
      for (std::size_t n = 0; n < term.names.size(); ++n) {
        const int id = mj_name2id(model, mjOBJ_BODY, term.names[n].c_str());
        if (id <= 0) {
          fail(term.key + ".bodies[" + std::to_string(n) + "]",
               "'" + term.names[n] + "' is not a body of model '" + task.model_file + "'; its bodies: " + joinNames(all));
        }
        bound.ids.push_back(id);
      }
      for (std::size_t e = 0; e < bound.ids.size(); ++e) bound.element_of_id.push_back(static_cast<int>(e));
      if (q == RandomizedQuantity::kBodyAddedMass) {
        for (const int b : bound.ids) {
          if (!(model->body_mass[b] + term.low > 0.0)) {
            std::ostringstream problem;
            problem << "adding " << term.low << " kg to body '" << mj_id2name(model, mjOBJ_BODY, b)
                    << "' (mass " << model->body_mass[b] << " kg) leaves no mass";
            fail(term.key + ".range", problem.str());
          }
        }
      }
    } else if (q == RandomizedQuantity::kGeomFriction) {
      elements = "geoms";
      if (term.names.empty()) {
        for (int g = 0; g < model->ngeom; ++g) bound.ids.push_back(g);
      }
      for (std::size_t n = 0; n < term.names.size(); ++n) {
        const int id = mj_name2id(model, mjOBJ_GEOM, term.names[n].c_str());
        if (id < 0) {
          fail(term.key + ".geoms[" + std::to_string(n) + "]",
               "'" + term.names[n] + "' is not a geom of model '" + task.model_file +
                   "'; its named geoms: " + joinNames(modelNames(model, mjOBJ_GEOM, 0, model->ngeom)));
        }
        bound.ids.push_back(id);
      }
      for (std::size_t e = 0; e < bound.ids.size(); ++e) bound.element_of_id.push_back(static_cast<int>(e));
    } else if (q == RandomizedQuantity::kJointDamping || q == RandomizedQuantity::kJointArmature) {
      elements = "joints";
      std::vector<int> joints;
      if (term.names.empty()) {
        for (int j = 0; j < model->njnt; ++j) joints.push_back(j);
      }
      for (std::size_t n = 0; n < term.names.size(); ++n) {
        const int id = mj_name2id(model, mjOBJ_JOINT, term.names[n].c_str());
        if (id < 0) {
          fail(term.key + ".joints[" + std::to_string(n) + "]",
               "'" + term.names[n] + "' is not a joint of model '" + task.model_file + "'; its joints: " +
                   joinNames(modelNames(model, mjOBJ_JOINT, 0, model->njnt)));
        }
        joints.push_back(id);
      }
      for (std::size_t e = 0; e < joints.size(); ++e) {
        const int j = joints[e];
        for (int d = 0; d < dofCount(model->jnt_type[j]); ++d) {
          bound.ids.push_back(model->jnt_dofadr[j] + d);
          bound.element_of_id.push_back(static_cast<int>(e));
        }
      }
      bound.elements = static_cast<int>(joints.size());
    } else {  // actuator_strength, pd_stiffness, pd_damping: the task's actuators (model order)
      elements = "actuators";
      for (std::size_t n = 0; n < term.names.size(); ++n) {
        const auto it = std::find(task.actuators.begin(), task.actuators.end(), term.names[n]);
        if (it == task.actuators.end()) {
          fail(term.key + ".actuators[" + std::to_string(n) + "]",
               "'" + term.names[n] + "' is not one of the task's actuators: " + joinNames(task.actuators));
        }
        bound.ids.push_back(static_cast<int>(it - task.actuators.begin()));
      }
      if (term.names.empty()) {
        for (int a = 0; a < model->nu; ++a) bound.ids.push_back(a);
      }
      for (std::size_t e = 0; e < bound.ids.size(); ++e) bound.element_of_id.push_back(static_cast<int>(e));
      const bool pd = q == RandomizedQuantity::kPdStiffness || q == RandomizedQuantity::kPdDamping;
      if (pd && task.action_mode != ActionMode::kPosition) {
        fail(term.key + ".type", "PD gains exist in action.mode position only");
      }
    }
    if (bound.elements == 0) bound.elements = static_cast<int>(bound.ids.size());
    if (bound.ids.empty()) fail(term.key + "." + elements, "the model has none");
    bound.first_draw = draw_count_;
    bound.draws = (term.per_element ? bound.elements : 1) * axesOf(term);
    draw_count_ += bound.draws;
    needs_set_const_ |= q != RandomizedQuantity::kGeomFriction && q != RandomizedQuantity::kJointDamping &&
                        q != RandomizedQuantity::kPdStiffness && q != RandomizedQuantity::kPdDamping;
    terms_.push_back(bound);
  }
  if (terms_.empty()) return;
  nominal_mass_.assign(model->body_mass, model->body_mass + model->nbody);
  nominal_inertia_.assign(model->body_inertia, model->body_inertia + 3 * model->nbody);
  nominal_ipos_.assign(model->body_ipos, model->body_ipos + 3 * model->nbody);
  nominal_friction_.assign(model->geom_friction, model->geom_friction + 3 * model->ngeom);
  nominal_damping_.assign(model->dof_damping, model->dof_damping + model->nv);
  nominal_armature_.assign(model->dof_armature, model->dof_armature + model->nv);
  nominal_gear_.assign(model->actuator_gear, model->actuator_gear + 6 * model->nu);
}

void DomainRandomization::draw(Rng* rng, mjModel* model, mjData* data) {
  if (terms_.empty()) return;
  draws_.resize(static_cast<std::size_t>(draw_count_));
  for (const BoundTerm& bound : terms_) {
    const RandomizationTerm& t = bound.term;
    for (int d = 0; d < bound.draws; ++d) {
      double value = 0.0;
      if (t.distribution == DrawDistribution::kUniform) {
        value = rng->uniform(t.low, t.high);
      } else {
        value = std::exp(rng->uniform(std::log(t.low), std::log(t.high)));
      }
      // A fixed perturbation is exactly its value (exp(log(x)) need not be x).
      if (t.low == t.high) value = t.low;
      draws_[static_cast<std::size_t>(bound.first_draw + d)] = value;
    }
  }
  write(model, data);
}

void DomainRandomization::check(const std::vector<double>& draws) const {
  if (static_cast<int>(draws.size()) != draw_count_) {
    throw std::invalid_argument("SimState.randomization: " + std::to_string(draws.size()) +
                                " draws, the task's randomization makes " + std::to_string(draw_count_));
  }
  for (const BoundTerm& bound : terms_) {
    for (int d = 0; d < bound.draws; ++d) {
      const int i = bound.first_draw + d;
      const double value = draws[static_cast<std::size_t>(i)];
      const std::string field = "SimState.randomization[" + std::to_string(i) + "] (" + bound.term.key + ")";
      if (!std::isfinite(value)) throw std::invalid_argument(field + ": not finite");
      if (bound.term.isScale() && !(value > 0.0)) {
        throw std::invalid_argument(field + ": a scale must be > 0, got " + std::to_string(value));
      }
      if (bound.term.quantity == RandomizedQuantity::kBodyAddedMass) {
        for (std::size_t k = 0; k < bound.ids.size(); ++k) {
          if (bound.term.per_element && bound.element_of_id[k] != d) continue;
          const double mass = nominal_mass_[static_cast<std::size_t>(bound.ids[k])] + value;
          if (!(mass > 0.0)) {
            throw std::invalid_argument(field + ": leaves body " + std::to_string(bound.ids[k]) +
                                        " a mass of " + std::to_string(mass) + " kg");
          }
        }
      }
    }
  }
}

void DomainRandomization::apply(const std::vector<double>& draws, mjModel* model, mjData* data) {
  if (terms_.empty() || draws == draws_) return;
  draws_ = draws;
  write(model, data);
}

void DomainRandomization::write(mjModel* model, mjData* data) {
  std::copy(nominal_mass_.begin(), nominal_mass_.end(), model->body_mass);
  std::copy(nominal_inertia_.begin(), nominal_inertia_.end(), model->body_inertia);
  std::copy(nominal_ipos_.begin(), nominal_ipos_.end(), model->body_ipos);
  std::copy(nominal_friction_.begin(), nominal_friction_.end(), model->geom_friction);
  std::copy(nominal_damping_.begin(), nominal_damping_.end(), model->dof_damping);
  std::copy(nominal_armature_.begin(), nominal_armature_.end(), model->dof_armature);
  std::copy(nominal_gear_.begin(), nominal_gear_.end(), model->actuator_gear);
  std::fill(stiffness_scale_.begin(), stiffness_scale_.end(), 1.0);
  std::fill(damping_scale_.begin(), damping_scale_.end(), 1.0);
  for (const BoundTerm& bound : terms_) {
    const double* draw = draws_.data() + bound.first_draw;
    const int axes = axesOf(bound.term);
    for (std::size_t k = 0; k < bound.ids.size(); ++k) {
      const int id = bound.ids[k];
      const double* value = draw + (bound.term.per_element ? axes * bound.element_of_id[k] : 0);
      switch (bound.term.quantity) {
        case RandomizedQuantity::kBodyMass:
          model->body_mass[id] *= value[0];
          for (int i = 0; i < 3; ++i) model->body_inertia[3 * id + i] *= value[0];
          break;
        case RandomizedQuantity::kBodyAddedMass: {
          const double before = model->body_mass[id];
          model->body_mass[id] = before + value[0];
          const double ratio = model->body_mass[id] / before;
          for (int i = 0; i < 3; ++i) model->body_inertia[3 * id + i] *= ratio;
          break;
        }
        case RandomizedQuantity::kBodyComOffset:
          for (int i = 0; i < 3; ++i) model->body_ipos[3 * id + i] += value[i];
          break;
        case RandomizedQuantity::kGeomFriction:
          model->geom_friction[3 * id] *= value[0];
          break;
        case RandomizedQuantity::kJointDamping:
          model->dof_damping[id] *= value[0];
          break;
        case RandomizedQuantity::kJointArmature:
          model->dof_armature[id] *= value[0];
          break;
        case RandomizedQuantity::kActuatorStrength:
          for (int i = 0; i < 6; ++i) model->actuator_gear[6 * id + i] *= value[0];
          break;
        case RandomizedQuantity::kPdStiffness:
          stiffness_scale_[static_cast<std::size_t>(id)] *= value[0];
          break;
        case RandomizedQuantity::kPdDamping:
          damping_scale_[static_cast<std::size_t>(id)] *= value[0];
          break;
      }
    }
  }
  if (needs_set_const_) mj_setConst(model, data);
}

}  // namespace trpo_ros
