#include "trpo_ros/sim/batch_collector.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>

namespace trpo_ros {
namespace {

std::uint64_t ceilDiv(std::uint64_t a, std::uint64_t b) { return (a + b - 1) / b; }

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

BatchCollectorHooks withDefaults(BatchCollectorHooks hooks) {
  if (!hooks.publish || !hooks.registered_workers) {
    throw std::invalid_argument("BatchCollector: publish and registered_workers are required");
  }
  if (!hooks.now) hooks.now = steadySeconds;
  if (!hooks.running) hooks.running = [] { return true; };
  return hooks;
}

}  // namespace

std::string newRunId() {
  std::random_device device;
  const auto clock = static_cast<std::uint64_t>(
      std::chrono::system_clock::now().time_since_epoch().count());
  std::mt19937_64 engine((static_cast<std::uint64_t>(device()) << 32) ^ device() ^
                         static_cast<std::uint64_t>(::getpid()) ^ clock);
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(engine()));
  return text;
}

BatchCollector::BatchCollector(BatchCollectorSettings settings, BatchCollectorHooks hooks)
    : settings_(std::move(settings)), hooks_(withDefaults(std::move(hooks))) {}

std::uint64_t BatchCollector::batchAmount() const {
  return settings_.vine ? static_cast<std::uint64_t>(settings_.vine_settings.q_values_per_batch)
                        : static_cast<std::uint64_t>(settings_.batch_steps);
}

std::uint64_t BatchCollector::lastWorkers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_responders_.size();
}

std::string BatchCollector::senders() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return senders_;
}

void BatchCollector::begin(std::uint32_t version, const StochasticPolicy& policy, bool prefetch) {
  std::lock_guard<std::mutex> lock(mutex_);
  beginLocked(version, policy);
  prefetched_ = prefetch;
}

void BatchCollector::beginLocked(std::uint32_t version, const StochasticPolicy& policy) {
  collecting_ = true;
  prefetched_ = false;
  version_ = version;
  // A copy: the trainer may change while a late batch is screened.
  screen_policy_ = std::make_shared<const StochasticPolicy>(policy);
  rejected_ = 0;
  last_rejection_.clear();
  collected_ = 0;
  batches_.clear();
  answered_.clear();
  responders_.clear();
  dropped_ = 0;
  sends_ = 0;
  resends_ = 0;
  gather_start_ = hooks_.now();
  last_batch_time_ = gather_start_;
  // The master keeps listing a worker that was killed, so the registered workers may
  // overcount; the workers that answered last time are the better estimate.
  const std::uint64_t registered = std::max<std::uint64_t>(1, hooks_.registered_workers());
  std::uint64_t workers = registered;
  if (!last_responders_.empty()) {
    workers = std::min<std::uint64_t>(last_responders_.size(), registered);
  } else if (settings_.workers > 0) {
    workers = static_cast<std::uint64_t>(settings_.workers);
  }
  requestLocked(1, batchAmount(), workers);
}

void BatchCollector::cancel() {
  std::lock_guard<std::mutex> lock(mutex_);
  collecting_ = false;
  prefetched_ = false;
  batches_.clear();
}

void BatchCollector::idle(std::uint32_t version) {
  BatchRequest idle;
  idle.policy_version = version;
  idle.run_id = settings_.run_id;
  std::lock_guard<std::mutex> lock(mutex_);
  hooks_.publish(idle);
}

void BatchCollector::requestLocked(std::uint32_t request_id, std::uint64_t amount,
                                   std::uint64_t workers) {
  BatchRequest request;
  request.policy_version = version_;
  request.request_id = request_id;
  request.run_id = settings_.run_id;
  if (!settings_.vine) {
    request.mode = "single_path";
    request.steps = static_cast<std::uint32_t>(
        std::min<std::uint64_t>(settings_.max_request_steps, ceilDiv(amount, workers)));
  } else {
    const VineSettings& v = settings_.vine_settings;
    request.mode = "vine";
    // Q-values per worker in whole rollout-set states, and enough trunks (at the
    // configured trunks per Q-value) for the rollout set.
    const std::uint64_t k = v.actions_per_state;
    const std::uint64_t q = ceilDiv(ceilDiv(amount, workers), k) * k;
    std::uint64_t trunks = std::max<std::uint64_t>(
        1, ceilDiv(static_cast<std::uint64_t>(v.num_trunks) * q, v.q_values_per_batch));
    trunks = std::max(trunks, ceilDiv(q / k, v.trunk_length));
    request.vine_trunks = static_cast<std::uint32_t>(trunks);
    request.vine_trunk_length = static_cast<std::uint32_t>(v.trunk_length);
    request.vine_q_values = static_cast<std::uint32_t>(q);
    request.vine_actions_per_state = static_cast<std::uint32_t>(k);
    request.vine_rollout_length = static_cast<std::uint32_t>(v.rollout_length);
    request.vine_gamma = v.gamma;
  }
  request_id_ = request_id;
  request_ = request;
  request_time_ = hooks_.now();
  sent_time_ = request_time_;
  expected_answers_ = workers;
  answers_this_request_ = 0;
  first_answer_seconds_ = 0.0;
  ++sends_;
  hooks_.publish(request_);
  if (hooks_.debug) {
    hooks_.debug("version " + std::to_string(version_) + " request " +
                 std::to_string(request_id) + " to " + std::to_string(workers) +
                 " workers for " + std::to_string(amount));
  }
}

void BatchCollector::resendLocked() {
  sent_time_ = hooks_.now();
  ++sends_;
  ++resends_;
  hooks_.publish(request_);
  if (hooks_.debug) {
    hooks_.debug("version " + std::to_string(version_) + " request " +
                 std::to_string(request_id_) + " sent again");
  }
}

bool BatchCollector::dropsLocked(const BatchAnswer& a) const {
  return !collecting_ || a.run_id != settings_.run_id || a.policy_version != version_ ||
         a.request_id == 0 || a.request_id > request_id_ ||
         answered_.count(Key(a.request_id, a.worker)) > 0;
}

void BatchCollector::countLateAnswerLocked(const BatchAnswer& a) {
  // An answer to the collection that finished (full) before it came: its worker is alive
  // and is counted in the next split. Else a first split over fewer workers than answer
  // (train.launch's local workers, with more on other hosts) would repeat every
  // iteration: each worker sampling a larger share and most of the shares dropped.
  const bool in_progress = collecting_ && a.policy_version == version_;
  if (!finished_any_ || in_progress || a.run_id != settings_.run_id ||
      a.policy_version != finished_version_ || a.request_id == 0) {
    return;
  }
  last_responders_.insert(a.worker);
}

BatchCollector::Receipt BatchCollector::receive(const BatchAnswer& answer,
                                                const std::function<ExperienceBatch()>& convert,
                                                std::string* why) {
  const Key key(answer.request_id, answer.worker);
  std::shared_ptr<const StochasticPolicy> policy;  // of the version being collected
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (dropsLocked(answer)) {
      ++dropped_;
      countLateAnswerLocked(answer);
      if (why) {
        *why = "not asked for (version " + std::to_string(answer.policy_version) + ", request " +
               std::to_string(answer.request_id) + ", run '" + answer.run_id + "')";
      }
      return Receipt::kDropped;
    }
    policy = screen_policy_;
  }
  // Conversion and screening take a while: the lock is free meanwhile.
  ExperienceBatch batch;
  try {
    batch = convert();
    screenExperience(batch, *policy, settings_.bounds);
  } catch (const std::invalid_argument& error) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++rejected_;
    last_rejection_ = answer.worker + ": " + error.what();
    if (why) *why = error.what();
    return Receipt::kRejected;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!collecting_ || answer.policy_version != version_ || answered_.count(key)) {
      countLateAnswerLocked(answer);
      if (why) *why = "its collection ended while it was screened";
      return Receipt::kDropped;
    }
    // A worker that answered is alive, also when its batch is not needed: the next
    // collection splits over it (counting only the batches used would shrink the split
    // whenever a few answers fill the batch, and then the rest are dropped every time).
    responders_.insert(answer.worker);
    // Full already: a late answer may come in before the waiting side stops; a batch
    // is never larger than it needs to be.
    if (collected_ >= batchAmount()) {
      ++dropped_;
      if (why) *why = "the batch is full";
      return Receipt::kDropped;
    }
    answered_.insert(key);
    last_batch_time_ = hooks_.now();
    if (answer.request_id == request_id_ && answers_this_request_++ == 0) {
      first_answer_seconds_ = last_batch_time_ - request_time_;
    }
    collected_ += answer.amount;
    batches_.emplace_back(key, std::move(batch));
  }
  arrived_.notify_all();
  return Receipt::kKept;
}

BatchCollector::Progress BatchCollector::poll(std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  return pollLocked(error);
}

BatchCollector::Progress BatchCollector::pollLocked(std::string* error) {
  const std::uint64_t needed = batchAmount();
  if (collected_ >= needed) return Progress::kComplete;
  if (stopping_ || !hooks_.running()) {
    *error = "the learner is shutting down";
    return Progress::kStopped;
  }
  const double now = hooks_.now();
  if (now - last_batch_time_ >= settings_.timeout) {
    const std::uint64_t registered = hooks_.registered_workers();
    std::ostringstream message;
    message << "no experience arrived for policy version " << version_ << " within "
            << settings_.timeout << " s (~timeout): got " << collected_ << " of " << needed
            << " " << (settings_.vine ? "Q-values" : "environment steps") << " in "
            << batches_.size() << " batches, after " << sends_ << " requests (" << resends_
            << " of them sent again); " << registered << " rollout workers registered on "
            << settings_.topic;
    if (dropped_ > 0) {
      message << "; dropped " << dropped_ << " batches of other runs, policy versions or requests";
    }
    if (rejected_ > 0) {
      message << "; rejected " << rejected_ << " batches (last: " << last_rejection_ << ")";
    }
    if (registered == 0) {
      message << ". Start rollout nodes for task " << settings_.task
              << " (roslaunch trpo_ros train.launch starts them)";
    }
    *error = message.str();
    return Progress::kTimedOut;
  }
  // Ask again for what is missing when every asked worker answered (a request is capped
  // at max_request_steps), or when some answered and the others are late by more than
  // twice the first answer's time: those are presumed gone.
  const bool all_answered = answers_this_request_ >= expected_answers_;
  const double straggler_wait = std::max(1.0, 2.0 * first_answer_seconds_);
  const bool stalled = answers_this_request_ > 0 && now - last_batch_time_ >= straggler_wait;
  if (all_answered || stalled) {
    requestLocked(request_id_ + 1, needed - collected_, answers_this_request_);
  } else if (now - std::max(last_batch_time_, sent_time_) >= settings_.resend_seconds) {
    // Nothing for a while: the request, or every answer to it, may have been lost.
    // Workers answer a request sent again once more (without sampling it again if
    // they already did).
    resendLocked();
  }
  return Progress::kCollecting;
}

std::vector<ExperienceBatch> BatchCollector::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  return finishLocked();
}

std::vector<ExperienceBatch> BatchCollector::finishLocked() {
  collecting_ = false;
  prefetched_ = false;
  last_responders_ = responders_;
  finished_any_ = true;
  finished_version_ = version_;
  std::sort(batches_.begin(), batches_.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<ExperienceBatch> batches;
  std::set<std::string> senders;
  for (auto& entry : batches_) {
    senders.insert(entry.first.second);
    batches.push_back(std::move(entry.second));
  }
  senders_.clear();
  for (const std::string& sender : senders) senders_ += (senders_.empty() ? "" : ", ") + sender;
  batches_.clear();
  return batches;
}

bool BatchCollector::collect(std::uint32_t version, const StochasticPolicy& policy,
                             std::vector<ExperienceBatch>* batches, double* seconds,
                             std::string* error) {
  Progress progress = Progress::kCollecting;
  double start = 0.0;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (prefetched_ && collecting_ && version_ == version) {
      // Begun before the last value fit: the answers so far count; the timeout's
      // silence is counted from now, when the learner waits.
      prefetched_ = false;
      last_batch_time_ = std::max(last_batch_time_, hooks_.now());
    } else {
      beginLocked(version, policy);
    }
    start = gather_start_;
    while ((progress = pollLocked(error)) == Progress::kCollecting) {
      arrived_.wait_for(lock, std::chrono::milliseconds(20));
    }
    *batches = finishLocked();
  }
  idle(version);
  *seconds = hooks_.now() - start;
  return progress == Progress::kComplete;
}

void BatchCollector::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  arrived_.notify_all();
}

}  // namespace trpo_ros
