#include <algorithm>
#include "trpo_ros/sim/run_folder.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "trpo_ros/core/atomic_file.h"
#include "trpo_ros/core/iteration_outputs.h"
#include "trpo_ros/core/progress_csv.h"

namespace trpo_ros {
namespace {

constexpr const char* kFiles[] = {"progress.csv", "checkpoint.bin", "policy.trpo", "settings.yaml"};

std::vector<std::uint8_t> bytesOf(const std::string& text) {
  return std::vector<std::uint8_t>(text.begin(), text.end());
}

// A recorded value as the text RunSettings holds: a scalar as written, a list as
// "[a, b]", an empty value as "".
std::string settingText(const YAML::Node& node) {
  if (node.IsSequence()) {
    std::string text = "[";
    for (std::size_t i = 0; i < node.size(); ++i) {
      text += (i ? ", " : "") + settingText(node[i]);
    }
    return text + "]";
  }
  if (node.IsScalar()) return node.Scalar();
  return "";
}

}  // namespace

RunFolder::RunFolder(const std::string& folder) : folder_(folder) {
  const std::filesystem::path path(folder);
  std::filesystem::create_directories(path);
  progress_path_ = (path / "progress.csv").string();
  checkpoint_path_ = (path / "checkpoint.bin").string();
  policy_path_ = (path / "policy.trpo").string();
  settings_path_ = (path / "settings.yaml").string();
  // A write killed half-way leaves its temporary file (writeFileAtomically writes
  // NAME.tmp.XXXXXX, then renames it); the file it was to replace is intact.
  for (const auto& entry : std::filesystem::directory_iterator(path)) {
    const std::string name = entry.path().filename().string();
    for (const char* file : kFiles) {
      if (name.rfind(std::string(file) + ".tmp.", 0) == 0) std::filesystem::remove(entry.path());
    }
  }
}

bool RunFolder::hasCheckpoint() const { return std::filesystem::exists(checkpoint_path_); }
bool RunFolder::hasSettings() const { return std::filesystem::exists(settings_path_); }

std::string RunFolder::settingsDifferences(const RunSettings& run,
                                           const RunSettings& defaults) const {
  YAML::Node recorded;
  try {
    recorded = YAML::LoadFile(settings_path_);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(settings_path_ + ": not readable as YAML: " + e.what());
  }
  if (!recorded.IsMap() && !recorded.IsNull()) {
    throw std::invalid_argument(settings_path_ + ": not a map of settings");
  }
  std::string differences;
  for (const auto& [key, value] : run) {
    const YAML::Node node = recorded.IsMap() ? recorded[key] : YAML::Node();
    if (!node.IsDefined()) {
      const auto fallback = std::find_if(defaults.begin(), defaults.end(),
                                         [&key = key](const auto& entry) { return entry.first == key; });
      if (fallback != defaults.end() && fallback->second == value) continue;
    }
    const std::string before = node.IsDefined() ? settingText(node) : "(not recorded)";
    if (before != value) {
      differences += (differences.empty() ? "" : ", ") + key + " " + before + " (now " + value + ")";
    }
  }
  return differences;
}

void RunFolder::writeSettings(const RunSettings& run) const {
  YAML::Emitter out;
  out << YAML::Comment(
             "Settings of the run that wrote checkpoint.bin (learner_node); a resume with other\n"
             "settings is refused unless ~resume is true (./trpo train --resume, resume:=true).")
      << YAML::Newline << YAML::BeginMap;
  for (const auto& [key, value] : run) {
    out << YAML::Key << key << YAML::Value;
    // Lists ("[64, 64]") are written as YAML lists, everything else as a string.
    if (!value.empty() && value.front() == '[') {
      out << YAML::Flow << YAML::Load(value);
    } else {
      out << value;
    }
  }
  out << YAML::EndMap << YAML::Newline;
  if (!out.good()) throw std::invalid_argument("settings.yaml: " + out.GetLastError());
  writeFileAtomically(settings_path_, bytesOf(out.c_str()));
}

bool RunFolder::cutProgress(std::uint64_t iteration, double* wall_seconds) const {
  if (wall_seconds) *wall_seconds = 0.0;
  std::ifstream in(progress_path_);
  if (!in) return false;
  std::string line, kept;
  bool header = true, changed = false;
  while (std::getline(in, line)) {
    if (header) {
      kept += line + "\n";
      header = false;
      continue;
    }
    if (in.eof()) {  // a last line without its newline was cut by a crash
      changed = true;
      break;
    }
    const std::uint64_t row_iteration = std::strtoull(line.c_str(), nullptr, 10);
    if (row_iteration == 0 || row_iteration > iteration) {
      changed = true;
      continue;
    }
    kept += line + "\n";
    std::istringstream fields(line);
    std::string field;
    for (int column = 0; column < 5 && std::getline(fields, field, ','); ++column) {
      if (column == 4 && wall_seconds) *wall_seconds = std::strtod(field.c_str(), nullptr);
    }
  }
  in.close();
  if (changed) writeFileAtomically(progress_path_, bytesOf(kept));
  return changed;
}

void RunFolder::writeIteration(const IterationResult& result, double wall_seconds,
                               double sampling_seconds,
                               const std::vector<std::uint8_t>& policy_bytes,
                               const std::vector<std::uint8_t>& checkpoint_bytes) const {
  // The policy file is renamed first, the checkpoint last: the checkpoint is what a
  // resume trusts (it cuts progress.csv back to it and rewrites the policy file from it).
  OutputFile policy{policy_path_, policy_bytes, std::nullopt};
  if (std::filesystem::is_regular_file(policy_path_)) {
    policy.previous = readFileBytes(policy_path_, std::numeric_limits<std::size_t>::max());
  }
  writeIterationOutputs(progress_path_, progressHeader(),
                        progressRow(result, wall_seconds, sampling_seconds) + "\n",
                        {policy, OutputFile{checkpoint_path_, checkpoint_bytes, std::nullopt}});
}

}  // namespace trpo_ros
