#include "trpo_ros/core/column_blocks.h"

#include <cstring>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "trpo_ros/core/mlp.h"
#include "trpo_ros/core/policy.h"

namespace trpo_ros {
namespace {

TEST(ColumnBlocks, CoverTheColumnsInOrderWithAlignedBoundaries) {
  for (Eigen::Index n : {0, 1, 63, 64, 65, 128, 130, 2048, 2085, 100000}) {
    for (int blocks : {1, 2, 3, 7}) {
      const auto b = columnBlocks(n, blocks);
      ASSERT_GE(b.size(), 1u);
      ASSERT_LE(static_cast<int>(b.size()), blocks);
      EXPECT_EQ(b.front().first, 0);
      EXPECT_EQ(b.back().second, n);
      for (std::size_t i = 0; i < b.size(); ++i) {
        EXPECT_LE(b[i].first, b[i].second);
        if (i > 0) EXPECT_EQ(b[i].first, b[i - 1].second);
        if (i + 1 < b.size()) {
          EXPECT_EQ(b[i].second % kColumnAlignment, 0) << "n " << n << " blocks " << blocks;
          EXPECT_GT(b[i].second, b[i].first) << "an empty block before the last";
        }
      }
    }
  }
  // As equal as the alignment allows: 2 blocks of a 128-sample minibatch are 64 + 64.
  EXPECT_EQ(columnBlocks(128, 2)[0].second, 64);
  EXPECT_EQ(columnBlocks(128, 3).size(), 2u);
  EXPECT_EQ(columnBlocks(64, 2).size(), 1u);
  // A whole batch's forward pass splits only into blocks of kMinBatchColumnsPerThread.
  EXPECT_EQ(columnBlocks(16000, 2, kMinBatchColumnsPerThread).size(), 1u);
  EXPECT_EQ(columnBlocks(16384, 2, kMinBatchColumnsPerThread).size(), 2u);
  EXPECT_EQ(columnBlocks(100000, 64, kMinBatchColumnsPerThread).size(), 12u);
  EXPECT_THROW(columnBlocks(10, 0), std::invalid_argument);
  EXPECT_THROW(columnBlocks(-1, 2), std::invalid_argument);
}

template <typename Matrix>
bool bitEqual(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(typename Matrix::Scalar) * a.size()) == 0;
}

// The contract the threads rely on: a forward pass over the blocks, column by column, is
// bit for bit the pass over the whole batch (policy and value networks, both precisions).
TEST(ColumnBlocks, AForwardPassOverTheBlocksIsBitForBitTheOnePass) {
  PolicyArchitecture architecture;
  architecture.distribution = "gaussian";
  architecture.observation_size = 11;
  architecture.action_size = 3;
  architecture.hidden_sizes = {64, 64};
  StochasticPolicy policy(architecture, 5);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 0.1);
  Eigen::VectorXd theta = policy.theta();
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta(i) += normal(rng);
  for (Eigen::Index n : {130, 2085, 25000}) {
    Eigen::MatrixXd x(11, n);
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = 3.0 * normal(rng);
    Eigen::MatrixXd whole, part;
    policy.distributions(theta, x, &whole);
    for (int blocks : {2, 3}) {
      Eigen::MatrixXd joined(whole.rows(), n);
      for (const auto& [begin, end] : columnBlocks(n, blocks)) {
        policy.distributions(theta, x.middleCols(begin, end - begin), &part);
        joined.middleCols(begin, end - begin) = part;
      }
      EXPECT_TRUE(bitEqual(whole, joined)) << "policy, n " << n << ", blocks " << blocks;
    }
    // The value network in float, as the fit runs it.
    MlpLayout layout;
    layout.input_size = 11;
    layout.hidden_sizes = {64, 64};
    layout.output_size = 1;
    const Mlp mlp(layout);
    Eigen::VectorXd value_theta;
    mlp.initialize(9, 1.0, &value_theta);
    const Eigen::VectorXf theta_f = value_theta.cast<float>();
    const Eigen::MatrixXf x_f = x.cast<float>();
    MlpWorkspaceF workspace;
    Eigen::MatrixXf whole_f, part_f;
    mlp.forward(theta_f, x_f, &workspace, &whole_f);
    Eigen::MatrixXf joined_f(1, n);
    for (const auto& [begin, end] : columnBlocks(n, 2)) {
      mlp.forward(theta_f, x_f.middleCols(begin, end - begin), &workspace, &part_f);
      joined_f.middleCols(begin, end - begin) = part_f;
    }
    EXPECT_TRUE(bitEqual(whole_f, joined_f)) << "value network, n " << n;
  }
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
