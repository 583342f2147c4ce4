// Bit-exact reference of the built-in tasks: a seeded Environment runs a fixed action
// sequence (large actions, so clamping and terminations happen; forced resets; a restored
// state near the episode limit, so truncation happens) and every observation, reward and
// terminated/truncated flag must equal, bit for bit, the trajectory recorded in
// test/sim/data/<task>.txt. The files were recorded from the hand-written C++ task table
// before the tasks became files (config/tasks/), so they hold the task files to the old
// behaviour.
//
// To re-record (only when a task's behaviour is meant to change):
//   TRPO_RECORD_TASK_REFERENCE=1 task_reference_test

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "trpo_ros/sim/environment.h"

namespace trpo_ros {
namespace {

const std::string kDataDir = TRPO_SOURCE_DIR "/test/sim/data";
constexpr int kSteps = 240;
constexpr std::uint64_t kSeed = 7;
constexpr std::uint64_t kStream = 3;

const char* const kBuiltInTasks[] = {"cartpole",      "cartpole_discrete", "swimmer",
                                     "hopper",        "walker2d",          "swimmer_paper",
                                     "hopper_paper",  "walker2d_paper"};

EnvironmentSettings settingsFor(const std::string& task) {
  EnvironmentSettings settings;
  settings.task = task;
  settings.seed = kSeed;
  settings.stream = kStream;
  return settings;
}

// Deterministic actions: smooth controls of amplitude 0.8 with bursts of 3 (beyond the
// [-1, 1] control range, so clamping matters and the walkers fall); discrete tasks
// alternate in runs of three.
Eigen::VectorXd actionAt(const Environment& env, int t) {
  Eigen::VectorXd action(env.actionSize());
  if (env.isDiscrete()) {
    action[0] = static_cast<double>((t / 3 + t % 2) % env.numActions());
    return action;
  }
  const double amplitude = (t % 9 < 2) ? 3.0 : 0.8;
  for (Eigen::Index i = 0; i < action.size(); ++i) {
    action[i] = amplitude * std::sin(0.7 * t + 2.1 * static_cast<double>(i));
  }
  return action;
}

// One line per step: step, episode step, reward, terminated, truncated, observation.
std::vector<std::vector<double>> trajectory(const std::string& task) {
  Environment env(settingsFor(task));
  std::vector<std::vector<double>> rows;
  for (int t = 0; t < kSteps; ++t) {
    if (t == 80 || t == 160) env.reset();
    if (t == 200) {
      // Start an episode three steps before its limit: the third step truncates.
      env.reset();
      SimSnapshot state = env.snapshot();
      state.episode_step = static_cast<std::uint32_t>(env.task().episode_limit - 3);
      env.restore(state);
    }
    const StepResult result = env.step(actionAt(env, t));
    std::vector<double> row = {static_cast<double>(t), static_cast<double>(env.episodeStep()),
                               result.reward, result.terminated ? 1.0 : 0.0,
                               result.truncated ? 1.0 : 0.0};
    const Eigen::VectorXd& obs = env.observation();
    row.insert(row.end(), obs.data(), obs.data() + obs.size());
    rows.push_back(row);
    if (result.done()) env.reset();
  }
  return rows;
}

std::string dataFile(const std::string& task) { return kDataDir + "/" + task + ".txt"; }

void record(const std::string& task, const std::vector<std::vector<double>>& rows) {
  std::ofstream out(dataFile(task));
  ASSERT_TRUE(out) << "cannot write " << dataFile(task);
  out << "# " << task << " seed " << kSeed << " stream " << kStream
      << ": step episode_step reward terminated truncated observation... (hex floats)\n";
  char buffer[64];
  for (const std::vector<double>& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::snprintf(buffer, sizeof(buffer), "%a", row[i]);
      out << (i ? " " : "") << buffer;
    }
    out << "\n";
  }
}

std::vector<std::vector<double>> load(const std::string& task) {
  std::ifstream in(dataFile(task));
  EXPECT_TRUE(in) << "cannot read " << dataFile(task);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::vector<double> row;
    std::string field;
    while (fields >> field) row.push_back(std::strtod(field.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

class TaskReference : public ::testing::TestWithParam<const char*> {};

TEST_P(TaskReference, TrajectoryEqualsTheRecordedOneBitForBit) {
  const std::string task = GetParam();
  const std::vector<std::vector<double>> rows = trajectory(task);
  if (std::getenv("TRPO_RECORD_TASK_REFERENCE") != nullptr) {
    record(task, rows);
    return;
  }
  const std::vector<std::vector<double>> expected = load(task);
  ASSERT_EQ(rows.size(), expected.size()) << task;
  int terminations = 0, truncations = 0;
  for (std::size_t t = 0; t < rows.size(); ++t) {
    ASSERT_EQ(rows[t].size(), expected[t].size()) << task << " step " << t;
    for (std::size_t i = 0; i < rows[t].size(); ++i) {
      // Representations, so that the sign of a zero counts too.
      ASSERT_EQ(std::memcmp(&rows[t][i], &expected[t][i], sizeof(double)), 0)
          << task << " step " << t << " field " << i << ": " << rows[t][i] << " vs recorded "
          << expected[t][i];
    }
    terminations += rows[t][3] != 0.0;
    truncations += rows[t][4] != 0.0;
  }
  // The sequence exercises both episode ends (the swimmer never terminates).
  EXPECT_EQ(truncations, 1) << task;
  if (task.rfind("swimmer", 0) != 0) {
    EXPECT_GT(terminations, 0) << task;
  }
}

INSTANTIATE_TEST_SUITE_P(BuiltInTasks, TaskReference, ::testing::ValuesIn(kBuiltInTasks));

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
