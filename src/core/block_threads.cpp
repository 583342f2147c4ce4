#include "trpo_ros/core/block_threads.h"

#include <stdexcept>
#include <string>

namespace trpo_ros {

BlockThreads::BlockThreads(int blocks) {
  if (blocks < 1) {
    throw std::invalid_argument("BlockThreads: blocks must be >= 1, got " + std::to_string(blocks));
  }
  threads_.reserve(static_cast<std::size_t>(blocks - 1));
  for (int b = 1; b < blocks; ++b) threads_.emplace_back(&BlockThreads::serve, this, b);
}

BlockThreads::~BlockThreads() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& thread : threads_) thread.join();
}

void BlockThreads::run(const std::function<void(int)>& work) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    work_ = &work;
    running_ = static_cast<int>(threads_.size());
    error_ = nullptr;
    ++generation_;
  }
  start_.notify_all();
  std::exception_ptr own_error;
  try {
    work(0);
  } catch (...) {
    own_error = std::current_exception();
  }
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return running_ == 0; });
  work_ = nullptr;
  if (own_error) std::rethrow_exception(own_error);
  if (error_) std::rethrow_exception(error_);
}

void BlockThreads::serve(int block) {
  unsigned long long seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    start_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    const std::function<void(int)>* work = work_;
    lock.unlock();
    std::exception_ptr error;
    try {
      (*work)(block);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error && !error_) error_ = error;
    if (--running_ == 0) done_.notify_one();
  }
}

}  // namespace trpo_ros
