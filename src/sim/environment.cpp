#include "trpo_ros/sim/environment.h"

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "trpo_ros/sim/base_orientation.h"

namespace trpo_ros {

namespace {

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

// A model's objects of one kind for messages; "(none)" says the model has none.
std::string namesOrNone(const std::vector<std::string>& names) {
  return names.empty() ? "(none)" : joinNames(names);
}

// Names of every model object of one type, for messages.
std::vector<std::string> namesOf(const mjModel* model, int type, int count) {
  std::vector<std::string> names;
  for (int i = 0; i < count; ++i) {
    const char* name = mj_id2name(model, type, i);
    if (name != nullptr && name[0] != '\0') names.emplace_back(name);
  }
  return names;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A private temporary file name (removed by the caller).
std::string temporaryPath(const std::string& suffix) {
  char pattern[] = "/tmp/trpo_task_model_XXXXXX";
  const int fd = mkstemp(pattern);
  if (fd < 0) throw ModelError(std::string("cannot create a temporary file: ") + std::strerror(errno));
  close(fd);
  std::remove(pattern);
  return std::string(pattern) + suffix;
}

// `xml` (MJCF) with the <compiler>'s meshdir and texturedir absolute: relative ones (or
// none) are taken from `folder`, the model's own, so that the file may be loaded from
// anywhere.
std::string withAbsoluteAssetFolders(std::string xml, const std::string& folder) {
  std::size_t compiler = xml.find("<compiler");
  if (compiler == std::string::npos) {
    const std::size_t root = xml.find("<mujoco");
    const std::size_t end = root == std::string::npos ? std::string::npos : xml.find('>', root);
    if (end == std::string::npos) return xml;
    xml.insert(end + 1, "\n  <compiler/>");
    compiler = end + 4;
  }
  for (const std::string attribute : {"meshdir", "texturedir"}) {
    const std::size_t tag_end = xml.find('>', compiler);
    const std::string key = " " + attribute + "=\"";
    const std::size_t at = xml.find(key, compiler);
    if (at != std::string::npos && at < tag_end) {
      const std::size_t start = at + key.size();
      const std::size_t stop = xml.find('"', start);
      const std::string value = xml.substr(start, stop - start);
      if (!value.empty() && value[0] == '/') continue;
      xml.replace(start, stop - start, folder + "/" + value);
    } else {
      const std::size_t insert = xml[tag_end - 1] == '/' ? tag_end - 1 : tag_end;
      xml.insert(insert, key + folder + "/\"");
    }
  }
  return xml;
}

// MJCF <motor> elements for the task's declared actuators, in action order.
std::string actuatorXml(const Task& task) {
  std::ostringstream xml;
  xml.precision(17);
  xml << "<actuator>\n";
  for (const ActuatorDeclaration& a : task.declared_actuators) {
    xml << "  <motor name=\"" << a.name << "\" joint=\"" << a.joint << "\" gear=\"" << a.gear
        << "\" ctrllimited=\"true\" ctrlrange=\"" << a.control_low << " " << a.control_high
        << "\"/>\n";
  }
  xml << "</actuator>\n";
  return xml.str();
}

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
                    "\">): its control is a joint target, not an effort. " + use_motor +
                    " and train position targets with action.mode: position and, for it, stiffness: " +
                    kp.str() + " (N m/rad or N/m) and damping (config/tasks.md)");
    }
    if (bias[1] == 0.0 && bias[2] == -gain[0]) {
      fail(key, actuator + " is a velocity servo (<velocity kv=\"" + kp.str() +
                    "\">): its control is a joint velocity, not an effort. " + use_motor +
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

Environment::Environment(const EnvironmentSettings& settings)
    : task_(settings.task_definition ? *settings.task_definition
                                     : resolveTask(settings.task, settings.task_file, settings.task_directory)),
      rng_(settings.seed, settings.stream) {
  if (settings.nominal) task_.robustness = Robustness();
  load();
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

void Environment::load() {
  const std::string& file = task_.model_file;
  const std::string where = "model file '" + file + "' (task file '" + task_.source_file + "')";
  {
    std::ifstream probe(file);
    if (!probe) throw ModelError(where + ": cannot be read: " + std::strerror(errno));
  }
  char error[1024] = "";
  model_ = mj_loadXML(file.c_str(), nullptr, error, sizeof(error));
  if (model_ == nullptr) throw ModelError(where + ": MuJoCo cannot load it: " + error);
  if (!task_.declared_actuators.empty()) {
    // MuJoCo loads URDF itself but a URDF has no actuators: save the loaded model as MJCF
    // (mj_saveLastXML), add the declared <motor>s, and load that.
    if (model_->nu != 0) {
      const std::string names = namesOrNone(namesOf(model_, mjOBJ_ACTUATOR, model_->nu));
      mj_deleteModel(model_);
      model_ = nullptr;
      throw TaskFileError("task file '" + task_.source_file + "': action.actuators: they declare "
                          "joints, but model '" + file + "' has actuators of its own (" + names +
                          "); list those by name instead");
    }
    for (const ActuatorDeclaration& a : task_.declared_actuators) {
      const int joint = mj_name2id(model_, mjOBJ_JOINT, a.joint.c_str());
      if (joint < 0 || (model_->jnt_type[joint] != mjJNT_HINGE && model_->jnt_type[joint] != mjJNT_SLIDE)) {
        std::vector<std::string> joints;
        for (int j = 0; j < model_->njnt; ++j) {
          const char* name = mj_id2name(model_, mjOBJ_JOINT, j);
          const int type = model_->jnt_type[j];
          if (name != nullptr && (type == mjJNT_HINGE || type == mjJNT_SLIDE)) joints.emplace_back(name);
        }
        mj_deleteModel(model_);
        model_ = nullptr;
        throw TaskFileError("task file '" + task_.source_file + "': " + a.key + ".joint: '" +
                            a.joint + "' is not a hinge or slide joint of model '" + file +
                            "'; its hinge and slide joints: " + namesOrNone(joints));
      }
    }
    const std::string saved = temporaryPath(".xml");
    const int ok = mj_saveLastXML(saved.c_str(), model_, error, sizeof(error));
    mj_deleteModel(model_);
    model_ = nullptr;
    if (!ok) {
      std::remove(saved.c_str());
      throw ModelError(where + ": MuJoCo cannot save it as MJCF: " + error);
    }
    std::string xml = readText(saved);
    std::remove(saved.c_str());
    const std::size_t end = xml.rfind("</mujoco>");
    if (end == std::string::npos) throw ModelError(where + ": MuJoCo's saved MJCF has no </mujoco>");
    xml.insert(end, actuatorXml(task_));
    // Written into a folder of our own (the model's may be read-only: an installed
    // package, another user's), with mesh and texture folders made absolute so that the
    // model's relative asset paths still resolve against its own folder.
    const std::size_t slash = file.rfind('/');
    const std::string folder = slash == std::string::npos ? "." : file.substr(0, slash);
    char* absolute = realpath(folder.c_str(), nullptr);
    const std::string model_folder = absolute != nullptr ? absolute : folder;
    std::free(absolute);
    xml = withAbsoluteAssetFolders(xml, model_folder);
    char private_folder[] = "/tmp/trpo_task_model_XXXXXX";
    if (mkdtemp(private_folder) == nullptr) {
      throw ModelError(std::string("cannot create a temporary folder: ") + std::strerror(errno));
    }
    const std::string target = std::string(private_folder) + "/model.xml";
    std::ofstream(target) << xml;
    model_ = mj_loadXML(target.c_str(), nullptr, error, sizeof(error));
    std::remove(target.c_str());
    rmdir(private_folder);
    if (model_ == nullptr) {
      // A declared joint the model lacks is the usual cause: name the valid ones.
      throw TaskFileError("task file '" + task_.source_file + "': action.actuators: MuJoCo "
                          "cannot add them to model '" + file + "': " + error);
    }
  }
  data_ = mj_makeData(model_);
}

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
      std::vector<std::string> bodies = namesOf(model_, mjOBJ_BODY, model_->nbody);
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
                   "'; its named geoms: " + namesOrNone(namesOf(model_, mjOBJ_GEOM, model_->ngeom)));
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
  const std::vector<std::string> model_actuators = namesOf(model_, mjOBJ_ACTUATOR, model_->nu);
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

void Environment::applyPd() {
  for (int a = 0; a < model_->nu; ++a) {
    const PdGains& gains = task_.pd[static_cast<std::size_t>(a)];
    const double q = data_->qpos[pd_qpos_[static_cast<std::size_t>(a)]];
    const double qd = data_->qvel[pd_dof_[static_cast<std::size_t>(a)]];
    const double kp = randomization_.empty() ? gains.stiffness : gains.stiffness * randomization_.stiffnessScale(a);
    const double kd = randomization_.empty() ? gains.damping : gains.damping * randomization_.dampingScale(a);
    const double tau = kp * (targets_[a] - q) - kd * qd;
    data_->ctrl[a] = std::clamp(tau / pd_gear_[static_cast<std::size_t>(a)], actuator_low_[a], actuator_high_[a]);
  }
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
  const std::size_t terms = task_.reward_terms.size();
  for (std::size_t t = 0; t < terms; ++t) {
    const RewardTerm& term = task_.reward_terms[t];
    if (term.kind != RewardKind::kForwardVelocity) continue;
    term_before_[t] = term.joint.empty() ? data_->xpos[3 * term_source_[t] + term.axis]
                                         : data_->qpos[term_source_[t]];
  }
  double impact = 0.0;
  double control_cost = 0.0;
  // A delayed command may change the controls within the step: |u|^2 is then averaged.
  const bool varying = position || delay_.enabled();
  for (int k = 0; k < task_.frame_skip; ++k) {
    if (robust_) disturb(first_substep + k);
    if (position) applyPd();
    if (varying) control_cost += this->control().squaredNorm();
    mj_step(model_, data_);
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
  const bool unhealthy = task_.unhealthy(binding_, inputs_);
  result.terminated = unhealthy && task_.terminate_when_unhealthy;
  result.truncated = !result.terminated && episode_step_ >= task_.episode_limit;
  for (std::size_t t = 0; t < terms; ++t) {
    const RewardTerm& term = task_.reward_terms[t];
    switch (term.kind) {
      case RewardKind::kForwardVelocity: {
        const double after = term.joint.empty() ? data_->xpos[3 * term_source_[t] + term.axis]
                                                : data_->qpos[term_source_[t]];
        term_values_[t] = (after - term_before_[t]) / dt_;
        break;
      }
      case RewardKind::kControlCost:
        term_values_[t] = control_cost;
        break;
      case RewardKind::kAliveBonus:
        term_values_[t] = 1.0;
        break;
      case RewardKind::kContactCost: {
        double cost = 0.0;
        double force[3];
        for (const int b : term_ids_[t]) {
          contactForces(&b, 1, force);
          for (const double f : force) {
            const double clipped = std::clamp(f, -term.clip, term.clip);
            cost += clipped * clipped;
          }
        }
        term_values_[t] = cost;
        break;
      }
      case RewardKind::kFootImpact:
        term_values_[t] = impact;
        break;
    }
  }
  result.reward = task_.reward(term_values_.data(), unhealthy);
  return result;
}

double Environment::impactNow() const {
  mjtNum force[6];
  double penalty = 0.0;
  for (std::size_t t = 0; t < task_.reward_terms.size(); ++t) {
    if (task_.reward_terms[t].kind != RewardKind::kFootImpact) continue;
    for (const int geom : term_ids_[t]) {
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
  }
  return penalty;
}

void Environment::contactForces(const int* bodies, std::size_t count, double* out) const {
  std::fill(out, out + 3 * count, 0.0);
  mjtNum local[6];
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& contact = data_->contact[c];
    const int body1 = model_->geom_bodyid[contact.geom1];
    const int body2 = model_->geom_bodyid[contact.geom2];
    for (std::size_t i = 0; i < count; ++i) {
      if (bodies[i] != body1 && bodies[i] != body2) continue;
      mj_contactForce(model_, data_, c, local);
      // The contact frame's rows are its axes in world coordinates, the first the normal
      // from geom1 to geom2; the force acts on geom2 along it and on geom1 against it.
      const double sign = bodies[i] == body2 ? 1.0 : -1.0;
      for (int axis = 0; axis < 3; ++axis) {
        double world = 0.0;
        for (int row = 0; row < 3; ++row) world += local[row] * contact.frame[3 * row + axis];
        out[3 * i + static_cast<std::size_t>(axis)] += sign * world;
      }
    }
  }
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

void Environment::applyCommand(const Eigen::Ref<const Eigen::VectorXd>& command) {
  if (task_.action_mode == ActionMode::kPosition) {
    for (int a = 0; a < model_->nu; ++a) targets_[a] = position_targets_.command(a, command[a]);
  } else {
    for (int a = 0; a < model_->nu; ++a) data_->ctrl[a] = command[a];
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
