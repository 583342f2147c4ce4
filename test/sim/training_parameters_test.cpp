// The one table of training knobs (sim/training_parameters.h) against the config files:
// a config key without a table entry (or a table entry without a config key) fails here.
#include "trpo_ros/sim/training_parameters.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "trpo_ros/sim/experiment.h"

namespace trpo_ros {
namespace {

const std::filesystem::path kConfigDir = TRPO_SOURCE_DIR "/config";

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

// The (key, value text) pairs of a config file, nested keys joined by '/'. The configs are
// nested maps of scalars and flow lists ("[64, 64]"), two-space indented, with comments
// after '#': that is all this reads.
std::vector<std::pair<std::string, std::string>> readConfig(const std::filesystem::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<std::pair<std::string, std::string>> entries;
  std::vector<std::pair<std::size_t, std::string>> parents;  // (indent, key) of open maps
  std::string line;
  while (std::getline(in, line)) {
    line = line.substr(0, line.find('#'));
    if (trim(line).empty()) continue;
    const std::size_t indent = line.find_first_not_of(' ');
    const std::size_t colon = line.find(':');
    EXPECT_NE(colon, std::string::npos) << path << ": " << line;
    if (colon == std::string::npos) continue;
    while (!parents.empty() && parents.back().first >= indent) parents.pop_back();
    std::string key;
    for (const auto& parent : parents) key += parent.second + "/";
    key += trim(line.substr(indent, colon - indent));
    const std::string value = trim(line.substr(colon + 1));
    if (value.empty()) {
      parents.emplace_back(indent, key.substr(key.rfind('/') + 1));
    } else {
      entries.emplace_back(key, value);
    }
  }
  return entries;
}

std::vector<std::filesystem::path> configFiles(const std::filesystem::path& folder = kConfigDir) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The experiment configs of ./trpo paper (config/paper/): they may also hold the
// derivative-free keys (cem/..., cma_es/...), which only trpo_experiment reads.
const std::filesystem::path kPaperConfigDir = kConfigDir / "paper";

ExperimentSettings readExperimentConfig(const std::filesystem::path& path) {
  ExperimentSettings s;
  for (const auto& entry : readConfig(path)) {
    setExperimentParameter(entry.first, entry.second, &s);
  }
  return s;
}

std::vector<std::string> tableNames() {
  TrainingParameters p;
  std::vector<std::string> names;
  forEachTrainingParameter(&p, [&](const char* name, auto*) { names.push_back(name); });
  return names;
}

bool isTransport(const std::string& key) {
  const std::vector<std::string>& transport = transportParameterNames();
  return std::find(transport.begin(), transport.end(), key) != transport.end();
}

TEST(TrainingParameters, ReaderFlattensNestedKeys) {
  const auto hopper = readConfig(kConfigDir / "hopper.yaml");
  ASSERT_GE(hopper.size(), 30u);
  EXPECT_EQ(hopper.front(), std::make_pair(std::string("total_steps"), std::string("1000000")));
  const auto has = [&](const std::string& key, const std::string& value) {
    return std::find(hopper.begin(), hopper.end(), std::make_pair(key, value)) != hopper.end();
  };
  EXPECT_TRUE(has("policy/hidden_sizes", "[64, 64]"));
  EXPECT_TRUE(has("batch_steps", "2048"));
  EXPECT_TRUE(has("vine/rollout_length", "100"));
  EXPECT_TRUE(has("trpo/step_rule", "trpo"));
  EXPECT_TRUE(has("value_function/learning_rate", "1.0e-3"));
}

TEST(TrainingParameters, EveryConfigKeyIsATableOrTransportKey) {
  const std::vector<std::string> names = tableNames();
  const std::vector<std::filesystem::path> files = configFiles();
  for (const char* required : {"hopper.yaml", "cartpole.yaml"}) {
    EXPECT_NE(std::find(files.begin(), files.end(), kConfigDir / required), files.end())
        << required;
  }
  for (const auto& file : files) {
    for (const auto& entry : readConfig(file)) {
      const bool in_table = std::find(names.begin(), names.end(), entry.first) != names.end();
      EXPECT_TRUE(in_table || isTransport(entry.first))
          << file.filename() << ": key " << entry.first
          << " is neither in forEachTrainingParameter nor in transportParameterNames";
    }
  }
}

// "Every knob is below" (config/hopper.yaml): a table entry without a config key would be
// a knob nobody can find.
TEST(TrainingParameters, EveryTableKeyIsInTheConfigs) {
  for (const char* file : {"hopper.yaml", "cartpole.yaml"}) {
    std::set<std::string> keys;
    for (const auto& entry : readConfig(kConfigDir / file)) keys.insert(entry.first);
    for (const std::string& name : tableNames()) {
      EXPECT_TRUE(keys.count(name)) << name << " is not in config/" << file;
    }
  }
}

TEST(TrainingParameters, NamesAndFieldsAreUnique) {
  TrainingParameters p;
  std::set<std::string> names;
  std::set<const void*> fields;
  forEachTrainingParameter(&p, [&](const char* name, auto* field) {
    EXPECT_TRUE(names.insert(name).second) << "duplicate name " << name;
    EXPECT_TRUE(fields.insert(field).second) << name << " shares its field with another name";
    EXPECT_FALSE(isTransport(name)) << name << " is also a transport key";
  });
  const std::vector<std::string>& transport = transportParameterNames();
  EXPECT_EQ(std::set<std::string>(transport.begin(), transport.end()).size(), transport.size());
}

// What ./trpo paper does: every key of a config file, with its text, through the table.
TEST(TrainingParameters, ExperimentAcceptsEveryConfigValue) {
  std::vector<std::filesystem::path> files = configFiles();
  const std::vector<std::filesystem::path> paper = configFiles(kPaperConfigDir);
  EXPECT_GE(paper.size(), 6u);
  files.insert(files.end(), paper.begin(), paper.end());
  for (const auto& file : files) {
    ExperimentSettings s;
    for (const auto& entry : readConfig(file)) {
      EXPECT_NO_THROW(setExperimentParameter(entry.first, entry.second, &s))
          << file.filename() << ": " << entry.first << ": " << entry.second;
    }
  }
  ExperimentSettings hopper;
  for (const auto& entry : readConfig(kConfigDir / "hopper.yaml")) {
    setExperimentParameter(entry.first, entry.second, &hopper);
  }
  EXPECT_EQ(hopper.total_steps, 1e6);
  EXPECT_EQ(hopper.policy.hidden_sizes, std::vector<int>({64, 64}));
  EXPECT_EQ(hopper.batch_steps, 2048);
  EXPECT_EQ(hopper.vine.num_trunks, 16);
  EXPECT_EQ(hopper.vine.q_values_per_batch, 2500);
  EXPECT_EQ(hopper.trainer.gamma, 0.995);
  EXPECT_EQ(hopper.trainer.gae_lambda, 0.97);
  EXPECT_TRUE(hopper.trainer.standardize_advantages);
  EXPECT_EQ(hopper.trainer.trpo.cg_iterations, 15);
  EXPECT_EQ(hopper.trainer.trpo.fvp_subsample, 1.0);
  EXPECT_EQ(hopper.trainer.trpo.fvp_threads, 2);
  EXPECT_EQ(hopper.trainer.value_function.minibatch_size, 128);
  EXPECT_EQ(hopper.trainer.value_function.learning_rate, 1.0e-3);
}

// The swimmer at the paper's exact settings (./trpo paper swimmer_exact): every
// algorithm's file holds Table 2's swimmer column and Figure 4's 50 iterations.
TEST(TrainingParameters, SwimmerExactConfigsHoldTable2) {
  for (const char* algorithm :
       {"single_path", "vine", "natural_gradient", "empirical_fisher", "cem", "cma_es"}) {
    const std::string file = std::string("swimmer_exact_") + algorithm + ".yaml";
    SCOPED_TRACE(file);
    const ExperimentSettings s = readExperimentConfig(kPaperConfigDir / file);
    EXPECT_EQ(s.iterations, 50);
    EXPECT_EQ(s.policy.hidden_sizes, std::vector<int>({30}));
    EXPECT_EQ(s.batch_steps, 50000);
    EXPECT_EQ(s.trainer.gae_lambda, 1.0);  // section 5.1: Monte Carlo returns
    EXPECT_EQ(s.trainer.gamma, 0.99);
    EXPECT_EQ(s.trainer.trpo.max_kl, 0.01);
    EXPECT_EQ(s.trainer.trpo.cg_iterations, 10);
    EXPECT_EQ(s.vine.num_trunks, 16);
    EXPECT_EQ(s.vine.trunk_length, 1000);
    EXPECT_EQ(s.vine.q_values_per_batch, 500);
    EXPECT_EQ(s.vine.actions_per_state, 4);
    EXPECT_EQ(s.vine.rollout_length, 50);
  }
  // CEM and CMA-ES: 50 candidate episodes of 1000 steps, the single path's 50k.
  EXPECT_EQ(readExperimentConfig(kPaperConfigDir / "swimmer_exact_cem.yaml").cem.population, 50);
  EXPECT_EQ(readExperimentConfig(kPaperConfigDir / "swimmer_exact_cma_es.yaml").cma_es.population,
            50);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
