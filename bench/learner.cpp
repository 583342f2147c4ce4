// ./trpo bench learner [--task T] [--sizes 2048,25000,100000] [--iterations 40,8,4] [--overlap 0|1]
//
// --overlap 0: the learner's ~overlap_value_fit off (default on), for a side-by-side run.
//
// How fast one learner node consumes experience, i.e. how many rollout hosts it can
// serve: a real learner_node (config/<task>.yaml, ~auto, an output folder it writes
// progress, checkpoint and policy to as in training) trains on recorded batches that
// this process sends back the moment a request comes: no simulation while it runs. One
// recorded worker (as many hosts would, it answers at once) sends a batch of the size
// asked (sampled once, before the clock starts, with the learner's first policy, then
// sent again with each request's version, id and run id, its distributions recomputed
// and its actions redrawn with that version's policy, as the learner's screening checks;
// the observations and rewards stay the recorded ones), so the learner's whole
// loop is measured:
// request, transport, conversion, update, value fit, outputs, policy publication.
// absorb_steps_per_s = environment steps of iterations 2..K / (stats of iteration K -
// stats of iteration 1), per batch size (first and last stats received). The machine may be shared: the load average is
// printed beside the numbers. Last line per size:
//   BENCH learner batch_steps=<B> absorb_steps_per_s=<x> update_s=<mean update seconds>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <ros/ros.h>

#include <trpo_ros/PolicyParams.h>
#include <trpo_ros/SampleRequest.h>
#include <trpo_ros/TrainingStats.h>
#include <trpo_ros/TrajectoryBatch.h>

#include "command_line.h"
#include "ros_harness.h"
#include "trpo_ros/core/normal_source.h"
#include "trpo_ros/ros/batch_conversions.h"
#include "trpo_ros/ros/policy_conversions.h"
#include "trpo_ros/sim/samplers.h"

namespace {

using bench::Clock;
using bench::fail;
using bench::secondsSince;

constexpr int kWorkers = 1;
constexpr std::uint64_t kActionNoiseSeed = 12;  ///< the replayed actions' noise (restamp)

// The recorded workers: answer every request of the current policy version at once
// with a batch of the asked size, sampled once per size.
class RecordedWorkers {
 public:
  explicit RecordedWorkers(const std::string& task) : task_(task) {
    trpo_ros::EnvironmentSettings settings;
    settings.task = task;
    environment_ = std::make_unique<trpo_ros::Environment>(settings);
    publisher_ = node_.advertise<trpo_ros::TrajectoryBatch>("/trajectories", 8);
    policy_subscriber_ = node_.subscribe("/policy", 1, &RecordedWorkers::onPolicy, this);
    request_subscriber_ =
        node_.subscribe("/learner/sample_request", 4, &RecordedWorkers::onRequest, this);
    stats_subscriber_ = node_.subscribe("/learner/stats", 100, &RecordedWorkers::onStats, this);
  }

  /// Waits for the learner's first policy and records a batch of `steps` steps with it
  /// (other sizes asked are recorded when first asked: ~max_request_steps caps a share).
  void record(int steps, double timeout) {
    const Clock::time_point start = Clock::now();
    std::shared_ptr<trpo_ros::StochasticPolicy> policy;
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        policy = first_policy_;
        if (policy && recorded_.count(steps)) return;
      }
      if (policy) break;
      if (secondsSince(start) > timeout) fail("no policy from the learner");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    auto msg = sample(policy.get(), steps);
    std::lock_guard<std::mutex> lock(mutex_);
    recorded_[steps] = msg;
  }

  struct Stats {
    std::vector<double> times;  ///< arrival of each iteration's stats, seconds since start
    std::vector<std::uint64_t> env_steps;
    std::vector<double> update_seconds;
  };
  Stats stats() {
    std::lock_guard<std::mutex> lock(mutex_);
    return stats_;
  }
  void resetStats() {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_ = Stats{};
    answered_.clear();
    version_ = 0;
    request_.reset();
    policy_.reset();  // the last learner's; the next one publishes its own version 0
  }

 private:
  std::shared_ptr<trpo_ros::TrajectoryBatch> sample(trpo_ros::StochasticPolicy* policy, int steps) {
    std::lock_guard<std::mutex> lock(sample_mutex_);
    trpo_ros::SinglePathSettings settings;
    settings.num_steps = steps;
    trpo_ros::SinglePathSampler sampler(environment_.get(), settings);
    trpo_ros::ExperienceBatch batch;
    sampler.sample(policy, &batch.paths);
    return std::make_shared<trpo_ros::TrajectoryBatch>(trpo_ros::toMsg(batch, "", task_));
  }

  void onPolicy(const trpo_ros::PolicyParams::ConstPtr& msg) {
    auto policy =
        std::make_shared<trpo_ros::StochasticPolicy>(trpo_ros::makePolicy(trpo_ros::fromMsg(*msg)));
    trpo_ros::SampleRequest::ConstPtr request;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      version_ = msg->version;
      policy_ = policy;
      if (!first_policy_) first_policy_ = policy;
      request = request_;
    }
    // The request may have come before its policy (two topics): answer it now.
    if (request) answer(request);
  }

  void onRequest(const trpo_ros::SampleRequest::ConstPtr& request) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      request_ = request;
      // Sent again: the learner heard no answer (one published before its subscription
      // connected is lost), so it is answered again, as rollout nodes do.
      answered_.erase(std::make_pair(request->policy_version, request->request_id));
    }
    answer(request);
  }

  /// Answers `request` once per time it is sent, when the policy of its version is here
  /// (as a rollout node).
  void answer(const trpo_ros::SampleRequest::ConstPtr& request) {
    std::shared_ptr<trpo_ros::TrajectoryBatch> recorded;
    std::shared_ptr<trpo_ros::StochasticPolicy> policy, current;
    const int steps = static_cast<int>(request->steps);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (request->mode != "single_path" || request->policy_version != version_ || !policy_ ||
          !first_policy_ || steps < 1) {
        return;
      }
      const auto key = std::make_pair(request->policy_version, request->request_id);
      if (answered_.count(key)) return;
      answered_.insert(key);
      const auto found = recorded_.find(steps);
      if (found != recorded_.end()) recorded = found->second;
      policy = first_policy_;
      current = policy_;
    }
    if (!recorded) {
      recorded = sample(policy.get(), steps);
      std::lock_guard<std::mutex> lock(mutex_);
      recorded_[steps] = recorded;
    }
    // The learner screens a batch's distributions against the version it claims: the
    // recorded states and actions go with the asked version's distributions. One
    // answer at a time (the message is shared by all of them).
    std::lock_guard<std::mutex> lock(answer_mutex_);
    restamp(*current, recorded.get());
    for (int w = 0; w < kWorkers; ++w) {
      recorded->policy_version = request->policy_version;
      recorded->request_id = request->request_id;
      recorded->run_id = request->run_id;
      recorded->worker = "/recorded_" + std::to_string(w);
      publisher_.publish(*recorded);
    }
  }

  /// Replaces msg's behaviour distributions by `policy`'s at its observations, and its
  /// actions by draws from them (the same noise every time): the first policy's actions
  /// become implausible under a policy that has moved (the learner's screening rejects
  /// an action more than 10 std from the mean), which stopped long runs.
  void restamp(const trpo_ros::StochasticPolicy& policy, trpo_ros::TrajectoryBatch* msg) {
    const Eigen::Index o = msg->observation_size, d = msg->distribution_size, n = msg->num_steps;
    const Eigen::Map<const Eigen::MatrixXd> observations(msg->observations.data(), o, n);
    Eigen::MatrixXd normalized, distributions;
    policy.normalizer().normalizeBatch(observations, &normalized);
    policy.distributions(policy.theta(), normalized, &distributions);
    Eigen::Map<Eigen::MatrixXd>(msg->distributions.data(), d, n) = distributions;
    const trpo_ros::Distribution& distribution = policy.distribution();
    Eigen::MatrixXd& noise = action_noise_[n];  // drawn once per batch size
    if (noise.cols() != n) {
      noise.resize(distribution.noiseSize(), n);
      trpo_ros::NormalSource(kActionNoiseSeed).fill(noise);
    }
    Eigen::Map<Eigen::MatrixXd> actions(msg->actions.data(), msg->action_size, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      distribution.sample(distributions.col(i), noise.col(i), actions.col(i));
    }
  }

  void onStats(const trpo_ros::TrainingStats::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.times.push_back(secondsSince(start_));
    stats_.env_steps.push_back(msg->env_steps);
    stats_.update_seconds.push_back(msg->update_seconds);
  }

  std::string task_;
  std::unique_ptr<trpo_ros::Environment> environment_;
  ros::NodeHandle node_;
  ros::Publisher publisher_;
  ros::Subscriber policy_subscriber_, request_subscriber_, stats_subscriber_;
  std::mutex mutex_;
  std::mutex sample_mutex_;  ///< the environment, one recording at a time
  std::mutex answer_mutex_;  ///< the recorded messages, one answer at a time
  trpo_ros::SampleRequest::ConstPtr request_;  ///< the newest request
  std::uint32_t version_ = 0;
  std::shared_ptr<trpo_ros::StochasticPolicy> first_policy_;
  std::shared_ptr<trpo_ros::StochasticPolicy> policy_;  ///< of version_
  std::map<int, std::shared_ptr<trpo_ros::TrajectoryBatch>> recorded_;
  std::map<Eigen::Index, Eigen::MatrixXd> action_noise_;  ///< restamp's, per batch size (answer_mutex_)
  std::set<std::pair<std::uint32_t, std::uint32_t>> answered_;
  Stats stats_;
  const Clock::time_point start_ = Clock::now();
};

}  // namespace

int main(int argc, char** argv) {
  namespace tools = trpo_ros::tools;
  const std::string usage =
      "usage: ./trpo bench learner [--task T] [--sizes B1,B2,..] [--iterations K1,K2,..] "
      "[--overlap 0|1]\n";
  std::string task = "hopper";
  std::vector<int> sizes = {2048, 25000, 100000};
  std::vector<int> iterations = {40, 8, 4};
  bool overlap = true;
  std::string sizes_text, iterations_text;
  tools::po::options_description options("options");
  options.add_options()
      ("task", tools::po::value(&task)->default_value(task), "task (config/<task>.yaml)")
      ("sizes", tools::po::value(&sizes_text), "batch sizes, e.g. 2048,25000,100000")
      ("iterations", tools::po::value(&iterations_text),
       "iterations per size (>= 2: the first is not timed), or one for all; default 40,8,4")
      ("overlap", tools::po::value(&overlap)->default_value(overlap), "~overlap_value_fit, 0 or 1");
  tools::parseOrExit("bench learner", usage, [&] {
    const auto values = tools::parseCommandLine(argc, argv, options, usage);
    if (values.count("sizes")) sizes = tools::parseIntList("--sizes", sizes_text, 1);
    if (values.count("iterations")) iterations = tools::parseIntList("--iterations", iterations_text, 2);
    if (iterations.size() == 1) iterations.resize(sizes.size(), iterations[0]);
    if (iterations.size() != sizes.size()) {
      throw tools::BadArguments("give one --iterations per size, or one for all");
    }
  });
  const std::string config = std::string(TRPO_SOURCE_DIR) + "/config/" + task + ".yaml";
  if (!std::filesystem::exists(config)) fail("no config " + config + " for task " + task);

  bench::Children children;
  const int port = bench::usePrivateMasterPort();
  bench::startMaster(&children, port, argc, argv, "bench_learner");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  RecordedWorkers workers(task);

  std::vector<std::string> lines;
  for (std::size_t s = 0; s < sizes.size(); ++s) {
    const int batch = sizes[s];
    const int share = (batch + kWorkers - 1) / kWorkers;
    const std::string output =
        (std::filesystem::temp_directory_path() / ("bench_learner_" + std::to_string(::getpid()) +
                                                   "_" + std::to_string(batch)))
            .string();
    std::filesystem::remove_all(output);
    // The learner's parameters: the task's config, then this run's settings.
    ros::param::del("/learner");
    const pid_t load = children.start({"rosparam", "load", config, "/learner"});
    if (children.wait(load, 60.0) != 0) fail("rosparam load " + config + " failed");
    ros::param::set("/learner/task", task);
    ros::param::set("/learner/mode", std::string("single_path"));
    ros::param::set("/learner/auto", true);
    ros::param::set("/learner/iterations", iterations[s]);
    ros::param::set("/learner/batch_steps", batch);
    ros::param::set("/learner/workers", kWorkers);
    ros::param::set("/learner/output", output);
    ros::param::set("/learner/overlap_value_fit", overlap);
    workers.resetStats();
    const pid_t learner = children.start({bench::besideMe("learner_node"), "__name:=learner"},
                                         output + ".log");
    workers.record(share, 60.0);
    const int status = children.wait(learner, 600.0 + 30.0 * iterations[s]);
    if (status != 0) fail("learner_node ended with status " + std::to_string(status) + " (log " + output + ".log)");
    const RecordedWorkers::Stats stats = workers.stats();
    // The stats are not latched: the last one may be lost when the learner shuts down
    // right after it. Steps and times between any two received ones give the rate.
    if (stats.times.size() < 2) {
      fail("the learner's stats of " + std::to_string(stats.times.size()) + " of " +
           std::to_string(iterations[s]) + " iterations arrived; need 2");
    }
    const std::size_t last = stats.times.size() - 1;
    const double steps = static_cast<double>(stats.env_steps[last] - stats.env_steps[0]);
    const double seconds = stats.times[last] - stats.times[0];
    double update = 0.0;
    for (std::size_t i = 1; i <= last; ++i) update += stats.update_seconds[i];
    update /= static_cast<double>(last);
    std::printf("batch %d steps (a recorded worker answering %d), overlap_value_fit %d: %zu timed "
                "iterations in %.2f s, update %.3f s per iteration (load average %s)\n",
                batch, share, overlap ? 1 : 0, last, seconds, update,
                bench::loadAverage().c_str());
    std::fflush(stdout);
    char line[256];
    std::snprintf(line, sizeof(line),
                  "BENCH learner batch_steps=%d absorb_steps_per_s=%.0f update_s=%.4f", batch,
                  steps / seconds, update);
    lines.push_back(line);
    std::filesystem::remove_all(output);
    std::filesystem::remove(output + ".log");
  }
  spinner.stop();
  ros::shutdown();
  for (const std::string& line : lines) std::printf("%s\n", line.c_str());
  return 0;
}
