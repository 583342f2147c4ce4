#include "trpo_ros/core/column_blocks.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace trpo_ros {

std::vector<std::pair<Eigen::Index, Eigen::Index>> columnBlocks(Eigen::Index n, int blocks,
                                                                Eigen::Index min_columns) {
  if (blocks < 1 || n < 0) {
    throw std::invalid_argument("columnBlocks: need blocks >= 1 and n >= 0, got blocks " +
                                std::to_string(blocks) + ", n " + std::to_string(n));
  }
  const Eigen::Index units = (n + kColumnAlignment - 1) / kColumnAlignment;
  const Eigen::Index count = std::max<Eigen::Index>(
      1, std::min<Eigen::Index>({static_cast<Eigen::Index>(blocks), units,
                                 n / std::max<Eigen::Index>(1, min_columns)}));
  std::vector<std::pair<Eigen::Index, Eigen::Index>> result;
  Eigen::Index begin = 0;
  for (Eigen::Index b = 0; b < count; ++b) {
    const Eigen::Index end =
        b + 1 == count ? n : std::min(n, ((b + 1) * units / count) * kColumnAlignment);
    result.emplace_back(begin, end);
    begin = end;
  }
  return result;
}

}  // namespace trpo_ros
