#include "model_loading.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "trpo_ros/sim/environment.h"  // ModelError

namespace trpo_ros {

namespace {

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

}  // namespace

const char* jointTypeName(int type) {
  switch (type) {
    case mjJNT_FREE: return "free";
    case mjJNT_BALL: return "ball";
    case mjJNT_SLIDE: return "slide";
    case mjJNT_HINGE: return "hinge";
    default: return "unknown";
  }
}

std::string namesOrNone(const std::vector<std::string>& names) {
  return names.empty() ? "(none)" : joinNames(names);
}

std::vector<std::string> modelObjectNames(const mjModel* model, int type, int count) {
  std::vector<std::string> names;
  for (int i = 0; i < count; ++i) {
    const char* name = mj_id2name(model, type, i);
    if (name != nullptr && name[0] != '\0') names.emplace_back(name);
  }
  return names;
}

mjModel* loadTaskModel(const Task& task) {
  const std::string& file = task.model_file;
  const std::string where = "model file '" + file + "' (task file '" + task.source_file + "')";
  {
    std::ifstream probe(file);
    if (!probe) throw ModelError(where + ": cannot be read: " + std::strerror(errno));
  }
  char error[1024] = "";
  mjModel* model = mj_loadXML(file.c_str(), nullptr, error, sizeof(error));
  if (model == nullptr) throw ModelError(where + ": MuJoCo cannot load it: " + error);
  if (!task.declared_actuators.empty()) {
    // MuJoCo loads URDF itself but a URDF has no actuators: save the loaded model as MJCF
    // (mj_saveLastXML), add the declared <motor>s, and load that.
    if (model->nu != 0) {
      const std::string names = namesOrNone(modelObjectNames(model, mjOBJ_ACTUATOR, model->nu));
      mj_deleteModel(model);
      model = nullptr;
      throw TaskFileError("task file '" + task.source_file + "': action.actuators: they declare "
                          "joints, but model '" + file + "' has actuators of its own (" + names +
                          "); list those by name instead");
    }
    for (const ActuatorDeclaration& a : task.declared_actuators) {
      const int joint = mj_name2id(model, mjOBJ_JOINT, a.joint.c_str());
      if (joint < 0 || (model->jnt_type[joint] != mjJNT_HINGE && model->jnt_type[joint] != mjJNT_SLIDE)) {
        std::vector<std::string> joints;
        for (int j = 0; j < model->njnt; ++j) {
          const char* name = mj_id2name(model, mjOBJ_JOINT, j);
          const int type = model->jnt_type[j];
          if (name != nullptr && (type == mjJNT_HINGE || type == mjJNT_SLIDE)) joints.emplace_back(name);
        }
        mj_deleteModel(model);
        model = nullptr;
        throw TaskFileError("task file '" + task.source_file + "': " + a.key + ".joint: '" +
                            a.joint + "' is not a hinge or slide joint of model '" + file +
                            "'; its hinge and slide joints: " + namesOrNone(joints));
      }
    }
    const std::string saved = temporaryPath(".xml");
    const int ok = mj_saveLastXML(saved.c_str(), model, error, sizeof(error));
    mj_deleteModel(model);
    model = nullptr;
    if (!ok) {
      std::remove(saved.c_str());
      throw ModelError(where + ": MuJoCo cannot save it as MJCF: " + error);
    }
    std::string xml = readText(saved);
    std::remove(saved.c_str());
    const std::size_t end = xml.rfind("</mujoco>");
    if (end == std::string::npos) throw ModelError(where + ": MuJoCo's saved MJCF has no </mujoco>");
    xml.insert(end, actuatorXml(task));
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
    model = mj_loadXML(target.c_str(), nullptr, error, sizeof(error));
    std::remove(target.c_str());
    rmdir(private_folder);
    if (model == nullptr) {
      // A declared joint the model lacks is the usual cause: name the valid ones.
      throw TaskFileError("task file '" + task.source_file + "': action.actuators: MuJoCo "
                          "cannot add them to model '" + file + "': " + error);
    }
  }
  return model;
}

}  // namespace trpo_ros
