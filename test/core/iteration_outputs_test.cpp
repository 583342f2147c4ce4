// The outputs of an iteration are written all or nothing (iteration_outputs.h): a
// failure at any step (the folder gone, a destination that cannot be replaced) leaves
// progress.csv, the policy file and the checkpoint as they were, with no temporary
// file left. And a writer killed with SIGKILL at random moments, many times, always
// leaves the previous policy file and checkpoint intact and loadable.
#include "trpo_ros/core/iteration_outputs.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "trpo_ros/core/atomic_file.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/core/trainer.h"

namespace trpo_ros {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> bytesOf(const std::string& text) {
  return std::vector<std::uint8_t>(text.begin(), text.end());
}

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

class IterationOutputsTest : public testing::Test {
 protected:
  void SetUp() override {
    char name[] = "/tmp/trpo_iteration_outputs_XXXXXX";
    ASSERT_NE(::mkdtemp(name), nullptr);
    folder_ = name;
    progress_ = (folder_ / "progress.csv").string();
    policy_ = (folder_ / "policy.trpo").string();
    checkpoint_ = (folder_ / "checkpoint.bin").string();
    writeIterationOutputs(progress_, "h", "1\n",
                          {{policy_, bytesOf("policy 1"), std::nullopt},
                           {checkpoint_, bytesOf("checkpoint 1"), std::nullopt}});
  }
  void TearDown() override { fs::remove_all(folder_); }

  void expectFirstIteration() const {
    EXPECT_EQ(read(progress_), "h\n1\n");
    EXPECT_EQ(read(policy_), "policy 1");
    EXPECT_EQ(read(checkpoint_), "checkpoint 1");
    for (const auto& entry : fs::directory_iterator(folder_)) {
      EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
    }
  }
  /// The second iteration's outputs; throws what writeIterationOutputs throws.
  void writeSecond() const {
    writeIterationOutputs(progress_, "h", "2\n",
                          {{policy_, bytesOf("policy 2"), bytesOf("policy 1")},
                           {checkpoint_, bytesOf("checkpoint 2"), bytesOf("checkpoint 1")}});
  }
  void expectFails(const std::string& fragment) const {
    try {
      writeSecond();
      ADD_FAILURE() << "no error";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }

  fs::path folder_;
  std::string progress_, policy_, checkpoint_;
};

TEST_F(IterationOutputsTest, WritesEverything) {
  expectFirstIteration();
  writeSecond();
  EXPECT_EQ(read(progress_), "h\n1\n2\n");
  EXPECT_EQ(read(policy_), "policy 2");
  EXPECT_EQ(read(checkpoint_), "checkpoint 2");
}

TEST_F(IterationOutputsTest, PolicyFileThatCannotBeReplacedChangesNothing) {
  fs::rename(policy_, folder_ / "saved");
  fs::create_directories(fs::path(policy_) / "blocker");
  expectFails("policy.trpo: rename failed");
  fs::remove_all(policy_);
  fs::rename(folder_ / "saved", policy_);
  expectFirstIteration();
}

TEST_F(IterationOutputsTest, CheckpointThatCannotBeReplacedPutsThePolicyFileBack) {
  fs::rename(checkpoint_, folder_ / "saved");
  fs::create_directories(fs::path(checkpoint_) / "blocker");
  expectFails("checkpoint.bin: rename failed");
  EXPECT_EQ(read(policy_), "policy 1") << "the renamed policy file was not put back";
  fs::remove_all(checkpoint_);
  fs::rename(folder_ / "saved", checkpoint_);
  expectFirstIteration();
}

TEST_F(IterationOutputsTest, FirstIterationThatFailsLeavesNoPolicyFile) {
  const fs::path fresh = folder_ / "fresh";
  fs::create_directories(fresh / "checkpoint.bin" / "blocker");
  EXPECT_THROW(writeIterationOutputs((fresh / "progress.csv").string(), "h", "1\n",
                                     {{(fresh / "policy.trpo").string(), bytesOf("p"), std::nullopt},
                                      {(fresh / "checkpoint.bin").string(), bytesOf("c"), std::nullopt}}),
               FileError);
  EXPECT_FALSE(fs::exists(fresh / "policy.trpo"));
  EXPECT_EQ(read(fresh / "progress.csv"), "") << "the row (and header) were not cut back";
}

TEST_F(IterationOutputsTest, VanishedFolderChangesNothing) {
  const std::string gone = (folder_ / "gone" / "progress.csv").string();
  try {
    writeIterationOutputs(gone, "h", "1\n",
                          {{(folder_ / "gone" / "policy.trpo").string(), bytesOf("p"), std::nullopt}});
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(folder_ / "gone"));
  expectFirstIteration();
}

// kill -9 at random moments of a writer that rewrites the policy file and the checkpoint
// in a loop (each write: temporary file, fsync, rename): every time, both files are
// complete and load, and their version never goes back.
TEST(CrashSafety, KillDuringWritesAlwaysLeavesLoadableFiles) {
  char name[] = "/tmp/trpo_crash_safety_XXXXXX";
  ASSERT_NE(::mkdtemp(name), nullptr);
  const fs::path folder(name);
  const std::string policy_path = (folder / "policy.trpo").string();
  const std::string checkpoint_path = (folder / "checkpoint.bin").string();
  PolicyArchitecture architecture;
  architecture.distribution = "gaussian";
  architecture.observation_size = 17;
  architecture.action_size = 6;
  architecture.hidden_sizes = {128, 128};  // ~20k parameters: writes take a while
  TrainerSettings settings;
  settings.value_function.hidden_sizes = {128, 128};
  Trainer trainer(architecture, settings, 7);
  PolicyFileContents contents = policyFileContents(trainer.policy());
  contents.task = "walker2d";
  contents.action_low = Eigen::VectorXd::Constant(6, -1.0);
  contents.action_high = Eigen::VectorXd::Constant(6, 1.0);
  savePolicyFile(policy_path, contents);
  trainer.saveCheckpoint(checkpoint_path);

  // Kills land anywhere in a write: uniformly within three writes' time (measured here,
  // fsync makes it depend on the disk) after the writer starts its loop.
  const auto write_start = std::chrono::steady_clock::now();
  for (int i = 0; i < 3; ++i) {
    savePolicyFile(policy_path, contents);
    trainer.saveCheckpoint(checkpoint_path);
  }
  const double write_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - write_start).count() / 3;
  std::mt19937 random(11);
  std::uniform_int_distribution<int> delay_us(0, static_cast<int>(3 * write_us) + 1);
  std::uint32_t last_version = 0;
  // At least 100 kills, and on until 10 of them landed inside a write (how many do
  // depends on the build and the machine: about half in the release build, a sixth or
  // fewer under AddressSanitizer, whose encoding before the write is slower).
  const int kMinKills = 100, kMaxKills = 1000, kMinInterrupted = 10;
  int interrupted = 0;
  int kills = 0;
  for (int kill = 0; kill < kMaxKills && (kill < kMinKills || interrupted < kMinInterrupted);
       ++kill) {
    kills = kill + 1;
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(ready[0]);
      const char byte = 1;
      if (::write(ready[1], &byte, 1) != 1) ::_exit(1);
      for (std::uint32_t version = last_version + 1;; ++version) {
        contents.policy_version = version;
        contents.theta.array() += 1e-3;
        savePolicyFile(policy_path, contents);
        trainer.saveCheckpoint(checkpoint_path);
      }
    }
    ::close(ready[1]);
    char byte = 0;
    ASSERT_EQ(::read(ready[0], &byte, 1), 1);
    ::close(ready[0]);
    ::usleep(static_cast<useconds_t>(delay_us(random)));
    ASSERT_EQ(::kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status));
    PolicyFileContents loaded;
    ASSERT_NO_THROW(loaded = loadPolicyFile(policy_path)) << "after kill " << kill;
    EXPECT_GE(loaded.policy_version, last_version);
    last_version = loaded.policy_version;
    Trainer restored(architecture, settings, 7);
    ASSERT_NO_THROW(restored.loadCheckpoint(checkpoint_path)) << "after kill " << kill;
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (entry.path().string().find(".tmp.") != std::string::npos) {
        ++interrupted;  // a write the kill cut short: left for the learner's resume to remove
        fs::remove(entry.path());
      }
    }
  }
  EXPECT_GT(last_version, 0u) << "the writer never finished a write";
  // Enough kills must land inside a write for the test to mean something.
  EXPECT_GE(interrupted, kMinInterrupted) << "too few of " << kills << " kills landed during a write";
  std::printf("%d kills, %d during a write (%.0f us per write pair), last policy version %u\n",
              kills, interrupted, write_us, last_version);
  fs::remove_all(folder);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
