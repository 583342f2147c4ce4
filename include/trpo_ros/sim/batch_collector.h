#pragma once
/// @file batch_collector.h
/// The learner's side of the sampling protocol (rollout_ros.h has the workers' side),
/// without ROS: requests go out through an injected publisher, answers come in as
/// headers with their experience, time comes from an injected clock.
///
/// A collection gathers one policy version's batch: batch_steps environment steps (single
/// path) or q_values Q-values (vine). Its first request is split over the workers that
/// answered the last collection (used or not, also after it finished), else `workers`,
/// else the registered workers, at most the registered ones. While data is missing it
/// asks again for the rest, split over the workers that answered, when every asked worker
/// answered (a share is capped at max_request_steps) or when some answered and the others
/// are late by more than max(1 s, twice the first answer's latency) (a killed worker
/// stays registered, so lateness says it is gone; its answer still counts if it comes).
/// After resend_seconds without a batch the current request is published again (a request
/// or answer lost to a connection not made yet). An answer is dropped when it is of
/// another run, version or request, repeats a (request, worker) already kept, or comes
/// after the batch is full; otherwise it is converted and screened (experience_screen.h)
/// and rejected with the reason, or kept. A collection fails after `timeout` seconds
/// without any batch. Batches are returned sorted by (request, worker), so the update
/// does not depend on arrival order.

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "trpo_ros/core/batch.h"
#include "trpo_ros/core/experience_screen.h"
#include "trpo_ros/core/policy.h"
#include "trpo_ros/sim/samplers.h"

namespace trpo_ros {

/// A request to the workers: the fields of trpo_ros/SampleRequest. An idle request
/// (nothing to sample) has request_id 0 and an empty mode.
struct BatchRequest {
  std::uint32_t policy_version = 0;
  std::uint32_t request_id = 0;  ///< 1, 2, ... within a policy version
  std::string run_id;
  std::string mode;              ///< "single_path", "vine" or "" (idle)
  std::uint32_t steps = 0;       ///< single path: environment steps per worker
  std::uint32_t vine_trunks = 0;
  std::uint32_t vine_trunk_length = 0;
  std::uint32_t vine_q_values = 0;
  std::uint32_t vine_actions_per_state = 0;
  std::uint32_t vine_rollout_length = 0;
  double vine_gamma = 0.0;
};

/// What identifies an answer (the header of trpo_ros/TrajectoryBatch).
struct BatchAnswer {
  std::string run_id;
  std::uint32_t policy_version = 0;
  std::uint32_t request_id = 0;
  std::string worker;
  std::uint64_t amount = 0;  ///< environment steps (single path) or Q-values (vine)
};

struct BatchCollectorSettings {
  bool vine = false;          ///< vine (Q-values) or single path (environment steps)
  int batch_steps = 25000;    ///< single path: environment steps per collection
  VineSettings vine_settings; ///< vine: trunks, trunk_length, q_values, K, rollout_length, gamma
  int max_request_steps = 50000;  ///< most single-path steps asked of one worker at once
  int workers = 0;            ///< workers of the first request before any answered (0: registered)
  double timeout = 60.0;      ///< s without any batch after which a collection fails
  double resend_seconds = 2.0;    ///< s without any batch after which a request is sent again
  std::string run_id;         ///< stamped on every request; answers must echo it
  ExperienceBounds bounds;    ///< what the task can produce (experience_bounds.h)
  std::string task;           ///< for the timeout message
  std::string topic = "trajectories";  ///< for the timeout message
};

/// What the collector needs from its node. Called with the collector's lock held.
struct BatchCollectorHooks {
  std::function<void(const BatchRequest&)> publish;  ///< sends a request (latched)
  std::function<std::uint64_t()> registered_workers;  ///< workers publishing answers
  std::function<double()> now;       ///< monotonic time, s (default: steady_clock)
  std::function<bool()> running;     ///< false once the node shuts down (default: true)
  std::function<void(const std::string&)> debug;  ///< optional debug log
};

class BatchCollector {
 public:
  /// @throws std::invalid_argument if `hooks.publish` or `hooks.registered_workers` is empty.
  BatchCollector(BatchCollectorSettings settings, BatchCollectorHooks hooks);

  enum class Receipt { kDropped, kRejected, kKept };
  enum class Progress { kCollecting, kComplete, kTimedOut, kStopped };

  /// Starts collecting `version`'s batch, screened against a copy of `policy` (kept for
  /// late answers), and publishes the first request. With `prefetch`, collect() of the
  /// same version takes this collection over (the answers so far count) instead of
  /// starting another.
  void begin(std::uint32_t version, const StochasticPolicy& policy, bool prefetch = false);
  /// Drops the collection in progress (its batches are lost); later answers are dropped.
  void cancel();
  /// Publishes an idle request of `version`.
  void idle(std::uint32_t version);

  /// Handles one answer: drops it, or converts it (`convert`, outside the lock; an
  /// std::invalid_argument it throws rejects the answer) and screens it, then keeps it.
  /// *why (if given) says why an answer was dropped or rejected.
  Receipt receive(const BatchAnswer& answer, const std::function<ExperienceBatch()>& convert,
                  std::string* why = nullptr);

  /// One step of the waiting side at hooks.now(): complete, failed (timeout, with
  /// *error), stopped, or still collecting (after asking again or resending if due).
  Progress poll(std::string* error);
  /// Ends the collection: its batches, sorted by (request, worker). Remembers the
  /// workers that answered (lastWorkers) and the senders (senders).
  std::vector<ExperienceBatch> finish();

  /// Collects `version`'s batch (takes a prefetched collection over or begins one),
  /// waiting until it is complete, then publishes an idle request.
  /// @return false with *error set on a timeout or a stop. *seconds: from the first
  /// request to the end.
  bool collect(std::uint32_t version, const StochasticPolicy& policy,
               std::vector<ExperienceBatch>* batches, double* seconds, std::string* error);

  /// Ends every wait (collect returns false); later collections stop at once.
  void stop();

  /// Amount of one collection: batch_steps (single path) or q_values (vine).
  std::uint64_t batchAmount() const;
  /// Workers that answered the last finished collection (used or not, also after it
  /// was full and finished: the next collection's first request is split over them).
  std::uint64_t lastWorkers() const;
  /// Workers whose batches the last finished collection returned, ", " separated.
  std::string senders() const;

 private:
  using Key = std::pair<std::uint32_t, std::string>;  ///< (request, worker)

  void beginLocked(std::uint32_t version, const StochasticPolicy& policy);
  void requestLocked(std::uint32_t request_id, std::uint64_t amount, std::uint64_t workers);
  void resendLocked();
  Progress pollLocked(std::string* error);
  std::vector<ExperienceBatch> finishLocked();
  bool dropsLocked(const BatchAnswer& answer) const;
  void countLateAnswerLocked(const BatchAnswer& answer);

  const BatchCollectorSettings settings_;
  const BatchCollectorHooks hooks_;

  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  bool stopping_ = false;
  bool collecting_ = false;
  bool prefetched_ = false;  ///< begun before collect(): collect() takes it over
  std::uint32_t version_ = 0;
  std::shared_ptr<const StochasticPolicy> screen_policy_;  ///< the version's, for screening
  std::uint32_t request_id_ = 0;      ///< current request of this version
  BatchRequest request_;              ///< its message
  double request_time_ = 0.0;         ///< when request_id_ was first published
  double sent_time_ = 0.0;            ///< when request_ was last published
  std::uint64_t expected_answers_ = 1;  ///< workers request_id_ was split over
  std::uint64_t answers_this_request_ = 0;
  double first_answer_seconds_ = 0.0;   ///< latency of the first answer to request_id_
  double gather_start_ = 0.0;           ///< when this version's first request went out
  double last_batch_time_ = 0.0;
  std::uint64_t sends_ = 0;    ///< requests published in this collection
  std::uint64_t resends_ = 0;  ///< of them, sent again after resend_seconds of silence
  std::uint64_t collected_ = 0;
  std::vector<std::pair<Key, ExperienceBatch>> batches_;
  std::set<Key> answered_;
  std::set<std::string> responders_;  ///< workers that answered this version, used or not
  std::uint64_t dropped_ = 0;
  std::uint64_t rejected_ = 0;
  std::string last_rejection_;  ///< "worker: reason"
  std::set<std::string> last_responders_;  ///< workers that answered the last finished version
  bool finished_any_ = false;
  std::uint32_t finished_version_ = 0;  ///< version of the last finished collection
  std::string senders_;
};

/// A new random run id (16 hex digits), different at every learner start: it tells the
/// batches of a stale worker of an earlier run apart (it is not authentication).
std::string newRunId();

}  // namespace trpo_ros
