#pragma once
/// @file column_blocks.h
/// A batch's columns split into contiguous blocks for threads whose results must not
/// depend on the split: each column of a column-wise computation (a forward pass) comes
/// out bit for bit as in one pass over the whole batch, because every block boundary is
/// a multiple of kColumnAlignment (a multiple of every SIMD width and of the column
/// blocking of Eigen's matrix products), so each column is computed by the same code
/// path as without the split.

#include <utility>
#include <vector>

#include <Eigen/Core>

namespace trpo_ros {

/// Columns per alignment unit of a block boundary.
constexpr Eigen::Index kColumnAlignment = 64;
/// Fewest columns per block of a whole batch's forward pass (the line search, the
/// Trainer's values): below it a thread's wake-up costs more than the block's work on a
/// loaded machine (`./trpo bench update`, 2,048 samples: advantage_ms 1.4 on one thread,
/// 30 on two at load 18), so small batches stay on one thread.
constexpr Eigen::Index kMinBatchColumnsPerThread = 8192;

/// [begin, end) of up to `blocks` contiguous blocks covering 0..n-1 in order, sizes as
/// equal as the alignment allows, each of at least `min_columns` but the only one;
/// fewer blocks when n is small (at least one, empty for n = 0).
/// @throws std::invalid_argument if blocks < 1 or n < 0.
std::vector<std::pair<Eigen::Index, Eigen::Index>> columnBlocks(
    Eigen::Index n, int blocks, Eigen::Index min_columns = kColumnAlignment);

}  // namespace trpo_ros
