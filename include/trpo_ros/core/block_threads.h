#pragma once
/// @file block_threads.h
/// A fixed set of threads that run one function on block indices 0..n-1 and wait for
/// all of them: for work split into blocks whose results are combined in block order,
/// so the outcome depends on the number of blocks and never on the timing.

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace trpo_ros {

class BlockThreads {
 public:
  /// n >= 1 blocks: block 0 runs on the calling thread, blocks 1..n-1 on n - 1 threads
  /// started here. @throws std::invalid_argument if n < 1.
  explicit BlockThreads(int blocks);
  ~BlockThreads();
  BlockThreads(const BlockThreads&) = delete;
  BlockThreads& operator=(const BlockThreads&) = delete;

  int blocks() const { return static_cast<int>(threads_.size()) + 1; }
  /// Runs work(b) for every block b, concurrently, and returns when all are done. The
  /// first exception a block throws is rethrown here (after every block has finished).
  /// Not reentrant: one run() at a time.
  void run(const std::function<void(int)>& work);

 private:
  void serve(int block);

  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* work_ = nullptr;
  unsigned long long generation_ = 0;  ///< counts run() calls: a thread's cue to start
  int running_ = 0;                    ///< blocks of the current run not yet finished
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace trpo_ros
