#include "trpo_ros/core/block_threads.h"

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

namespace trpo_ros {
namespace {

TEST(BlockThreads, EachRunCallsEveryBlockOnceBlockZeroOnTheCaller) {
  BlockThreads threads(3);
  EXPECT_EQ(threads.blocks(), 3);
  for (int run = 0; run < 200; ++run) {
    std::atomic<int> calls[3] = {0, 0, 0};
    std::thread::id block_zero;
    threads.run([&](int b) {
      ++calls[b];
      if (b == 0) block_zero = std::this_thread::get_id();
    });
    // run() returns only after every block is done.
    ASSERT_EQ(calls[0] + 10 * calls[1] + 100 * calls[2], 111);
    ASSERT_EQ(block_zero, std::this_thread::get_id());
  }
}

TEST(BlockThreads, ABlocksExceptionReachesTheCallerAndTheThreadsStayUsable) {
  BlockThreads threads(2);
  EXPECT_THROW(threads.run([](int b) {
    if (b == 1) throw std::runtime_error("block 1 failed");
  }),
               std::runtime_error);
  EXPECT_THROW(threads.run([](int b) {
    if (b == 0) throw std::logic_error("block 0 failed");
  }),
               std::logic_error);
  std::atomic<int> sum{0};
  threads.run([&](int b) { sum += b + 1; });
  EXPECT_EQ(sum, 3);
}

TEST(BlockThreads, OneBlockStartsNoThreadAndZeroIsRefused) {
  BlockThreads one(1);
  int calls = 0;
  one.run([&](int b) { calls += b == 0; });
  EXPECT_EQ(calls, 1);
  EXPECT_THROW(BlockThreads(0), std::invalid_argument);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
