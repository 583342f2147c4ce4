#include "trpo_ros/core/reward_normalizer.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace trpo_ros {
namespace {

/// A single-path batch of one worker holding only what the normaliser reads: rewards,
/// segments (ends, terminal flags) and the number of episodes that ended.
ExperienceBatch batchOf(const std::string& worker, const std::vector<double>& rewards,
                        const std::vector<int>& ends, const std::vector<bool>& terminal,
                        int episodes_ended) {
  ExperienceBatch b;
  b.worker = worker;
  b.paths.rewards = Eigen::Map<const Eigen::VectorXd>(rewards.data(),
                                                      static_cast<Eigen::Index>(rewards.size()));
  b.paths.segment_ends = ends;
  b.paths.segment_terminal = terminal;
  b.paths.episode_returns.assign(static_cast<std::size_t>(episodes_ended), 0.0);
  return b;
}

void expectValues(const Eigen::VectorXd& actual, const std::vector<double>& expected) {
  ASSERT_EQ(actual.size(), static_cast<Eigen::Index>(expected.size()));
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(actual(static_cast<Eigen::Index>(i)), expected[i], 1e-12 * (1.0 + std::abs(expected[i])))
        << "entry " << i;
  }
}

// Two updates against sb3's VecNormalize stepped by hand (its RunningMeanStd formulas,
// the workers in lockstep, returns reset after a done), gamma 0.9, clip 2:
//  update 1: worker a ends an episode after step 2 (terminated) and is cut at step 4;
//            worker b is cut after 4 steps, in its first episode.
//  update 2: a continues its episode (R = 6.7 carried) and is truncated at the batch end;
//            b continues (R = 5.69 carried), is truncated after 1 step and terminates
//            after step 2; c is new (R = 0) with 3 steps, so the third lockstep update
//            holds c alone. The clip is hit twice (2.22 and 4.04 become 2).
TEST(RewardNormalizer, MatchesVecNormalizeByHand) {
  RewardNormalizerSettings settings;
  settings.enabled = true;
  settings.gamma = 0.9;
  settings.clip = 2.0;
  RewardNormalizer normalizer(settings);
  std::vector<Eigen::VectorXd> out;

  normalizer.normalize({batchOf("a", {1, 2, 3, 4}, {2, 4}, {true, false}, 1),
                        batchOf("b", {10, -5, 0.5, 2}, {4}, {false}, 0)},
                       &out);
  ASSERT_EQ(out.size(), 2u);
  expectValues(out[0], {0.2222192049619518, 0.59425150954871064, 1.0712647829668029,
                        1.5433751664593511});
  expectValues(out[1], {2.0, -1.4856287738717766, 0.17854413049446716, 0.77168758322967557});
  EXPECT_NEAR(normalizer.returns().at("a"), 6.7, 1e-12);
  EXPECT_NEAR(normalizer.returns().at("b"), 5.69, 1e-12);
  EXPECT_DOUBLE_EQ(normalizer.statistics().count, 8.0001);  // 1e-4 + 4 updates x 2

  normalizer.normalize({batchOf("a", {0.5, 1}, {2}, {false}, 1),
                        batchOf("b", {3, 100}, {1, 2}, {false, true}, 2),
                        batchOf("c", {-1, 2, -3}, {3}, {false}, 0)},
                       &out);
  ASSERT_EQ(out.size(), 3u);
  expectValues(out[0], {0.16480921791703462, 0.040393531366247543});
  expectValues(out[1], {0.98885530750220763, 2.0});
  expectValues(out[2], {-0.32961843583406925, 0.080787062732495085, -0.1242321091486089});
  EXPECT_NEAR(normalizer.statistics().mean, 10.467130219131871, 1e-11);
  EXPECT_NEAR(normalizer.statistics().var, 583.14263161942517, 1e-9);
  EXPECT_DOUBLE_EQ(normalizer.statistics().count, 15.0001);
  EXPECT_EQ(normalizer.returns().at("a"), 0.0);  // truncated at the batch end
  EXPECT_EQ(normalizer.returns().at("b"), 0.0);
  EXPECT_NEAR(normalizer.returns().at("c"), -2.01, 1e-12);
  EXPECT_NEAR(normalizer.scale(), std::sqrt(583.14263161942517 + 1e-8), 1e-9);
}

// One worker's two batches in one update are one stream: the same numbers as the stream
// in a single batch (the cut segment continues into the next batch).
TEST(RewardNormalizer, BatchesOfOneWorkerAreOneStream) {
  RewardNormalizerSettings settings;
  settings.gamma = 0.95;
  RewardNormalizer whole(settings), split(settings);
  std::vector<Eigen::VectorXd> a, b;
  whole.normalize({batchOf("w", {1, -2, 3, 0.25, 5}, {2, 5}, {false, false}, 1)}, &a);
  split.normalize({batchOf("w", {1, -2, 3}, {2, 3}, {false, false}, 1),
                   batchOf("w", {0.25, 5}, {2}, {false}, 0)},
                  &b);
  ASSERT_EQ(b.size(), 2u);
  for (int t = 0; t < 3; ++t) EXPECT_EQ(a[0](t), b[0](t)) << t;
  for (int t = 0; t < 2; ++t) EXPECT_EQ(a[0](3 + t), b[1](t)) << t;
  EXPECT_EQ(whole.statistics().var, split.statistics().var);
  EXPECT_EQ(whole.returns().at("w"), split.returns().at("w"));
}

TEST(RewardNormalizer, RefusesBadInputAndKeepsItsState) {
  RewardNormalizer normalizer;
  std::vector<Eigen::VectorXd> out;
  normalizer.normalize({batchOf("a", {1, 2}, {2}, {false}, 0)}, &out);
  const RunningMeanStd before = normalizer.statistics();
  const double running = normalizer.returns().at("a");
  try {
    normalizer.normalize({batchOf("a", {1, 2}, {2}, {false}, 0), batchOf("", {1}, {1}, {false}, 0)},
                         &out);
    ADD_FAILURE() << "accepted a batch without a worker";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("batch 1: names no worker"), std::string::npos) << e.what();
  }
  try {
    normalizer.normalize({batchOf("a", {1, 2, 3}, {1, 3}, {false, false}, 0)}, &out);
    ADD_FAILURE() << "accepted 2 segments with 0 episode returns";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2 segments but 0 episode returns"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(normalizer.statistics().var, before.var);
  EXPECT_EQ(normalizer.statistics().count, before.count);
  EXPECT_EQ(normalizer.returns().at("a"), running);
  EXPECT_EQ(normalizer.returns().size(), 1u);

  RunningMeanStd bad;
  bad.var = -1.0;
  EXPECT_THROW(normalizer.setState(bad, {}), std::invalid_argument);
  EXPECT_THROW(normalizer.setState(RunningMeanStd{}, {{"a", NAN}}), std::invalid_argument);
}

TEST(RewardNormalizer, SettingsProblemsNameTheKey) {
  RewardNormalizerSettings s;
  EXPECT_EQ(rewardNormalizerSettingsProblem(s), "");
  s.clip = 0.0;
  EXPECT_EQ(rewardNormalizerSettingsProblem(s), "reward_normalization/clip must be > 0 and finite, got 0");
  s.clip = 10.0;
  s.gamma = 1.5;
  EXPECT_EQ(rewardNormalizerSettingsProblem(s), "reward_normalization/gamma must be in [0, 1], got 1.5");
  EXPECT_THROW(RewardNormalizer{s}, std::invalid_argument);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
