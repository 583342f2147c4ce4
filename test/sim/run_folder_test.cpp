// The run folder (run_folder.h): settings.yaml written and compared (also the files of
// the earlier hand-written format), progress.csv cut back to a checkpoint, an
// iteration's row and files, and the temporary files of cut writes removed.
#include "trpo_ros/sim/run_folder.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "trpo_ros/core/progress_csv.h"

namespace trpo_ros {
namespace {

class RunFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = (std::filesystem::temp_directory_path() /
               ("run_folder_test_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name()))
                  .string();
    std::filesystem::remove_all(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  static std::string read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  static void write(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
  }

  std::string folder_;
};

RunSettings someSettings() {
  return {{"task", "hopper"},          {"task_file", ""},
          {"mode", "single_path"},     {"seed", "0"},
          {"policy/hidden_sizes", "[64, 64]"}, {"trpo/max_kl", "0.01"},
          {"trpo/step_rule", "trpo"},  {"standardize_advantages", "true"},
          {"value_function/hidden_sizes", "[]"}};
}

TEST_F(RunFolderTest, SettingsReadBackTheSame) {
  RunFolder folder(folder_);
  EXPECT_FALSE(folder.hasSettings());
  folder.writeSettings(someSettings());
  EXPECT_TRUE(folder.hasSettings());
  EXPECT_EQ(folder.settingsDifferences(someSettings()), "");
  const std::string text = read(folder.settingsPath());
  EXPECT_EQ(text.rfind("# Settings of the run that wrote checkpoint.bin", 0), 0u) << text;
  EXPECT_NE(text.find("policy/hidden_sizes: [64, 64]\n"), std::string::npos) << text;
}

TEST_F(RunFolderTest, DifferencesAreNamed) {
  RunFolder folder(folder_);
  folder.writeSettings(someSettings());
  RunSettings now = someSettings();
  now[3].second = "1";
  now[4].second = "[32]";
  now.emplace_back("gamma", "0.99");
  EXPECT_EQ(folder.settingsDifferences(now),
            "seed 0 (now 1), policy/hidden_sizes [64, 64] (now [32]), gamma (not recorded) "
            "(now 0.99)");
}

TEST_F(RunFolderTest, ReadsTheHandWrittenFormat) {
  // What learner_node wrote before settings.yaml went through yaml-cpp.
  std::filesystem::create_directories(folder_);
  write(folder_ + "/settings.yaml",
        "# Settings of the run that wrote checkpoint.bin (learner_node); a resume with other\n"
        "# settings is refused unless ~resume is true (./trpo train --resume, resume:=true).\n"
        "task: hopper\ntask_file: \nmode: single_path\nseed: 0\npolicy/hidden_sizes: [64, 64]\n"
        "trpo/max_kl: 0.01\ntrpo/step_rule: trpo\nstandardize_advantages: true\n"
        "value_function/hidden_sizes: []\n");
  RunFolder folder(folder_);
  EXPECT_EQ(folder.settingsDifferences(someSettings()), "");
}

TEST_F(RunFolderTest, ValuesThatLookLikeYamlSurvive) {
  RunFolder folder(folder_);
  RunSettings run = someSettings();
  run[1].second = "/tmp/tasks: mine #2/[x].yaml";
  folder.writeSettings(run);
  EXPECT_EQ(folder.settingsDifferences(run), "");
  EXPECT_NE(folder.settingsDifferences(someSettings()), "");
}

TEST_F(RunFolderTest, UnreadableSettingsNameTheFile) {
  RunFolder folder(folder_);
  write(folder.settingsPath(), "task: [unclosed\n");
  try {
    folder.settingsDifferences(someSettings());
    ADD_FAILURE() << "read a broken settings.yaml";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(folder.settingsPath()), std::string::npos) << e.what();
  }
}

TEST_F(RunFolderTest, ProgressIsCutBackToTheCheckpoint) {
  RunFolder folder(folder_);
  write(folder.progressPath(),
        "iteration,policy_version,env_steps,episodes,wall_seconds\n"
        "1,1,100,2,1.5\n2,2,200,3,2.75\n3,3,300,1,4\n4,4,4");  // 4: cut by a crash
  double wall = -1.0;
  EXPECT_TRUE(folder.cutProgress(2, &wall));
  EXPECT_EQ(wall, 2.75);
  EXPECT_EQ(read(folder.progressPath()),
            "iteration,policy_version,env_steps,episodes,wall_seconds\n1,1,100,2,1.5\n"
            "2,2,200,3,2.75\n");
  EXPECT_FALSE(folder.cutProgress(2, &wall));  // nothing more to cut
  EXPECT_FALSE(RunFolder(folder_ + "/empty").cutProgress(0, &wall));  // no file
  EXPECT_EQ(wall, 0.0);
}

// progress.csv's numbers read back as the doubles written, in their shortest form.
TEST(ProgressCsv, NumbersAreShortestAndExact) {
  EXPECT_EQ(exactNumber(0.1), "0.1");
  EXPECT_EQ(exactNumber(3602.67), "3602.67");
  EXPECT_EQ(exactNumber(2048.0), "2048");
  for (double value : {1.0 / 3.0, -2.0 / 7.0, 1e-300, 5e-324, 1.7976931348623157e308, -0.0,
                       123456789.123456789}) {
    const std::string text = exactNumber(value);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), value) << text;
    EXPECT_EQ(std::signbit(std::strtod(text.c_str(), nullptr)), std::signbit(value)) << text;
  }
  EXPECT_EQ(exactNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(exactNumber(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_TRUE(std::isnan(std::strtod(exactNumber(std::nan("")).c_str(), nullptr)));
}

TEST_F(RunFolderTest, IterationWritesRowPolicyAndCheckpoint) {
  RunFolder folder(folder_);
  IterationResult result;
  result.iteration = 1;
  result.policy_version = 1;
  result.env_steps = 2048;
  result.episodes = 3;
  result.mean_return = 0.1;
  result.trpo.accepted = true;
  folder.writeIteration(result, 1.25, 0.5, {1, 2, 3}, {4, 5});
  const std::string progress = read(folder.progressPath());
  EXPECT_EQ(progress, progressHeader() + "\n" + progressRow(result, 1.25, 0.5) + "\n");
  // Each double in its shortest exact form.
  EXPECT_EQ(progress.substr(progressHeader().size() + 1, 19), "1,1,2048,3,1.25,0.1");
  EXPECT_EQ(read(folder.policyPath()), std::string("\x01\x02\x03"));
  EXPECT_EQ(read(folder.checkpointPath()), std::string("\x04\x05"));
  EXPECT_TRUE(folder.hasCheckpoint());
  result.iteration = 2;
  folder.writeIteration(result, 2.5, 0.5, {6}, {7});
  EXPECT_EQ(read(folder.progressPath()), progress + progressRow(result, 2.5, 0.5) + "\n");
  EXPECT_EQ(read(folder.policyPath()), std::string("\x06"));
}

TEST_F(RunFolderTest, OpeningRemovesTemporaryFilesOfCutWrites) {
  std::filesystem::create_directories(folder_);
  write(folder_ + "/checkpoint.bin.tmp.AbC123", "half");
  write(folder_ + "/policy.trpo.tmp.x", "half");
  write(folder_ + "/notes.tmp.1", "mine");
  RunFolder folder(folder_);
  EXPECT_FALSE(std::filesystem::exists(folder_ + "/checkpoint.bin.tmp.AbC123"));
  EXPECT_FALSE(std::filesystem::exists(folder_ + "/policy.trpo.tmp.x"));
  EXPECT_TRUE(std::filesystem::exists(folder_ + "/notes.tmp.1"));
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
