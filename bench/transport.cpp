// ./trpo bench transport [--task T] [--steps N] [--rounds R] [--repeats K]
//
// Environment steps per second that reach the learner, measured side by side in one run:
//   ros      2 rollout_node processes (each its own MuJoCo, as train.launch starts them)
//            answering the learner's protocol: per round one SampleRequest of N steps per
//            worker on /learner/sample_request, one TrajectoryBatch back from each on
//            /trajectories, converted to ExperienceBatch (fromMsg, as the learner does).
//            Steps per second = 2 R N / (first request -> last batch converted).
//   inproc   the same sampling without ROS: 2 threads, each with its own Environment,
//            policy and SinglePathSampler, R batches of N steps each, in this process.
// Both use 2 workers on the machine's cores (2 processes vs 2 threads), the same task,
// the same 64-64 tanh Gaussian policy and batch sizes. The bench starts its own ROS
// master on a free loopback port and the rollout nodes, and stops them at the end. Each
// measurement runs `repeats` times, interleaved; the best of each counts (the machine
// is shared: interference only ever slows a run down). On a loaded machine wall-clock
// rates mostly measure the load, so the steps per CPU second are printed as well: CPU
// of the two rollout processes plus this process (receiving, converting) for ROS, of
// this process (the two threads) in-process.
// Last line: BENCH transport workers=2 ros_steps_per_s=<x> inproc_steps_per_s=<x> ratio=<x>

#include <netinet/in.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <trpo_ros/PolicyParams.h>
#include <trpo_ros/SampleRequest.h>
#include <trpo_ros/TrajectoryBatch.h>

#include "command_line.h"
#include "ros_harness.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/ros/batch_conversions.h"
#include "trpo_ros/ros/policy_conversions.h"
#include "trpo_ros/sim/samplers.h"

namespace {

using bench::besideMe;
using bench::Clock;
using bench::fail;
using bench::loadAverage;
using bench::secondsSince;

constexpr int kWorkers = 2;

// CPU seconds (user + system) of this process, all threads.
double ownCpuSeconds() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// CPU seconds of another process, from /proc/<pid>/stat (utime and stime, fields 14-15).
double processCpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t end_of_name = stat.rfind(')');  // the name may hold spaces
  if (end_of_name == std::string::npos) return 0.0;
  std::istringstream fields(stat.substr(end_of_name + 2));
  std::string field;
  double ticks = 0.0;
  for (int i = 3; i <= 15 && fields >> field; ++i) {
    if (i >= 14) ticks += std::stod(field);
  }
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// Environment steps, wall seconds and CPU seconds of one measurement.
struct Rate {
  double steps = 0.0, wall = 0.0, cpu = 0.0;
  double perWallSecond() const { return steps / wall; }
  double perCpuSecond() const { return steps / cpu; }
};

constexpr char kUsage[] =
    "usage: ./trpo bench transport [--task T] [--steps N] [--rounds R] [--repeats K]\n";

// The learner's side of the protocol: policy, requests, batches.
class Learner {
 public:
  Learner(const trpo_ros::PolicyFileContents& policy, int steps) : steps_(steps) {
    policy_publisher_ = node_.advertise<trpo_ros::PolicyParams>("/policy", 1, true);
    request_publisher_ = node_.advertise<trpo_ros::SampleRequest>("/learner/sample_request", 1, true);
    subscriber_ = node_.subscribe("/trajectories", 8, &Learner::onBatch, this);
    policy_publisher_.publish(trpo_ros::toMsg(policy));
    version_ = policy.policy_version;
  }

  /// Waits until both workers are connected both ways.
  void waitForWorkers(double timeout) {
    const Clock::time_point start = Clock::now();
    while (subscriber_.getNumPublishers() < kWorkers ||
           request_publisher_.getNumSubscribers() < kWorkers ||
           policy_publisher_.getNumSubscribers() < kWorkers) {
      if (secondsSince(start) > timeout) fail("the rollout nodes did not connect");
      ros::spinOnce();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  /// `rounds` requests, one after the other, answered by the processes `workers`.
  Rate run(int rounds, double timeout, const std::vector<pid_t>& workers) {
    const auto cpu = [&] {
      double seconds = ownCpuSeconds();
      for (pid_t pid : workers) seconds += processCpuSeconds(pid);
      return seconds;
    };
    const double cpu_start = cpu();
    const Clock::time_point start = Clock::now();
    std::uint64_t steps = 0;
    for (int round = 0; round < rounds; ++round) {
      answers_ = 0;
      trpo_ros::SampleRequest request;
      request.policy_version = version_;
      request.request_id = ++request_id_;
      request.mode = "single_path";
      request.steps = static_cast<std::uint32_t>(steps_);
      request_publisher_.publish(request);
      const Clock::time_point sent = Clock::now();
      while (answers_ < kWorkers) {
        if (secondsSince(sent) > timeout) fail("no answer from the rollout nodes");
        // Blocks until a batch arrives (or 10 ms): no polling cost in the CPU count.
        ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.01));
      }
      steps += steps_received_;
      steps_received_ = 0;
    }
    Rate rate;
    rate.wall = secondsSince(start);
    rate.cpu = cpu() - cpu_start;
    rate.steps = static_cast<double>(steps);
    return rate;
  }

 private:
  void onBatch(const trpo_ros::TrajectoryBatch::ConstPtr& msg) {
    if (msg->request_id != request_id_) return;
    const trpo_ros::ExperienceBatch batch = trpo_ros::fromMsg(*msg);
    steps_received_ += static_cast<std::uint64_t>(batch.paths.numSteps());
    ++answers_;
  }

  ros::NodeHandle node_;
  ros::Publisher policy_publisher_;
  ros::Publisher request_publisher_;
  ros::Subscriber subscriber_;
  int steps_;
  std::uint32_t version_ = 0;
  std::uint32_t request_id_ = 0;
  int answers_ = 0;
  std::uint64_t steps_received_ = 0;
};

// The same sampling in-process: kWorkers threads, each its own model, policy and sampler.
Rate inProcess(const trpo_ros::PolicyFileContents& policy, const std::string& task, int steps,
               int rounds, std::uint64_t seed) {
  std::vector<std::unique_ptr<trpo_ros::Environment>> environments;
  std::vector<std::unique_ptr<trpo_ros::StochasticPolicy>> policies;
  std::vector<std::unique_ptr<trpo_ros::SinglePathSampler>> samplers;
  for (int w = 0; w < kWorkers; ++w) {
    trpo_ros::EnvironmentSettings environment;
    environment.task = task;
    environment.stream = static_cast<std::uint64_t>(w);
    environments.push_back(std::make_unique<trpo_ros::Environment>(environment));
    policies.push_back(std::make_unique<trpo_ros::StochasticPolicy>(trpo_ros::makePolicy(policy)));
    trpo_ros::SinglePathSettings sampling;
    sampling.num_steps = steps;
    sampling.seed = seed;
    sampling.worker_id = static_cast<std::uint64_t>(w);
    samplers.push_back(
        std::make_unique<trpo_ros::SinglePathSampler>(environments.back().get(), sampling));
  }
  const double cpu_start = ownCpuSeconds();
  const Clock::time_point start = Clock::now();
  std::vector<std::thread> threads;
  std::vector<std::uint64_t> done(kWorkers, 0);
  for (int w = 0; w < kWorkers; ++w) {
    threads.emplace_back([&, w] {
      trpo_ros::PathBatch batch;
      for (int round = 0; round < rounds; ++round) {
        samplers[w]->sample(policies[w].get(), &batch);
        done[w] += static_cast<std::uint64_t>(batch.numSteps());
      }
    });
  }
  for (std::thread& t : threads) t.join();
  Rate rate;
  rate.wall = secondsSince(start);
  rate.cpu = ownCpuSeconds() - cpu_start;
  for (std::uint64_t d : done) rate.steps += static_cast<double>(d);
  return rate;
}

}  // namespace

int main(int argc, char** argv) {
  namespace tools = trpo_ros::tools;
  std::string task = "hopper";
  int steps = 12500;  // per worker and round: a 25000-step batch (config/hopper.yaml)
  int rounds = 4;
  int repeats = 3;
  tools::po::options_description options("options");
  options.add_options()
      ("task", tools::po::value(&task)->default_value(task), "task")
      ("steps", tools::po::value(&steps)->default_value(steps), "steps per worker and round, >= 1")
      ("rounds", tools::po::value(&rounds)->default_value(rounds), "rounds, >= 1")
      ("repeats", tools::po::value(&repeats)->default_value(repeats), "repeats, >= 1");
  tools::parseOrExit("bench transport", kUsage, [&] {
    tools::parseCommandLine(argc, argv, options, kUsage);
    tools::requireAtLeast("--steps", steps, 1);
    tools::requireAtLeast("--rounds", rounds, 1);
    tools::requireAtLeast("--repeats", repeats, 1);
  });

  // A 64-64 tanh Gaussian policy (categorical for a discrete task) for the task.
  trpo_ros::EnvironmentSettings environment_settings;
  environment_settings.task = task;
  trpo_ros::PolicyFileContents policy;
  try {
    const trpo_ros::Environment environment(environment_settings);
    trpo_ros::PolicyArchitecture architecture;
    architecture.distribution = environment.isDiscrete() ? "categorical" : "gaussian";
    architecture.observation_size = environment.observationSize();
    architecture.action_size =
        environment.isDiscrete() ? environment.numActions() : environment.actionSize();
    architecture.hidden_sizes = {64, 64};
    policy = trpo_ros::policyFileContents(trpo_ros::StochasticPolicy(architecture, 1));
    policy.task = task;
    policy.joint_names = environment.task().observationJoints();
    policy.action_low = environment.controlLow();
    policy.action_high = environment.controlHigh();
    policy.policy_version = 1;
  } catch (const std::exception& error) {
    fail(error.what());
  }

  // Our own master on a free loopback port, and the two rollout nodes.
  bench::Children children;
  bench::startMaster(&children, bench::usePrivateMasterPort(), argc, argv, "bench_transport");
  std::vector<pid_t> workers;
  for (int w = 0; w < kWorkers; ++w) {
    workers.push_back(children.start(
        {besideMe("rollout_node"), "__name:=rollout_" + std::to_string(w), "_task:=" + task,
         std::string("_task_directory:=") + TRPO_SOURCE_DIR "/config/tasks",
         "_worker_id:=" + std::to_string(w), "_seed:=1"}));
  }
  Learner learner(policy, steps);
  learner.waitForWorkers(30.0);
  learner.run(1, 120.0, workers);  // warm-up: connections, first-touch of the batch buffers

  std::printf("task %s, %d workers, %d rounds of %d steps per worker, best of %d\n", task.c_str(),
              kWorkers, rounds, steps, repeats);
  Rate best_ros, best_inproc;
  double best_ros_cpu = 0.0, best_inproc_cpu = 0.0;
  for (int r = 0; r < repeats; ++r) {
    const Rate inproc = inProcess(policy, task, steps, rounds, static_cast<std::uint64_t>(r));
    const Rate over_ros = learner.run(rounds, 120.0, workers);
    std::printf("  repeat %d: ros %.0f steps/s (%.0f per CPU s), inproc %.0f steps/s (%.0f per CPU s)\n",
                r + 1, over_ros.perWallSecond(), over_ros.perCpuSecond(), inproc.perWallSecond(),
                inproc.perCpuSecond());
    std::fflush(stdout);
    if (over_ros.perWallSecond() > best_ros.perWallSecond() || r == 0) best_ros = over_ros;
    if (inproc.perWallSecond() > best_inproc.perWallSecond() || r == 0) best_inproc = inproc;
    best_ros_cpu = std::max(best_ros_cpu, over_ros.perCpuSecond());
    best_inproc_cpu = std::max(best_inproc_cpu, inproc.perCpuSecond());
  }
  ros::shutdown();
  std::printf("per CPU second: ros %.0f, inproc %.0f, ratio %.3f (load average now %s)\n",
              best_ros_cpu, best_inproc_cpu, best_ros_cpu / best_inproc_cpu, loadAverage().c_str());
  std::printf("BENCH transport workers=%d ros_steps_per_s=%.0f inproc_steps_per_s=%.0f ratio=%.3f\n",
              kWorkers, best_ros.perWallSecond(), best_inproc.perWallSecond(),
              best_ros.perWallSecond() / best_inproc.perWallSecond());
  return 0;
}
