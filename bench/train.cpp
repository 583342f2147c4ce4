// ./trpo bench train [--task T] [--iterations N] [--workers W] [--seed S] [--overlap 0|1]
//
// --overlap 0 trains with the learner's ~overlap_value_fit off (the value fit between
// sampling and publication, as before issue 12's overlap), for a side-by-side run.
//
// Training through the ROS graph against the machine's physical limit, in one run:
//   train   roslaunch trpo_ros train.launch (the task's default config, W rollout nodes,
//           ~auto for N iterations, its own master and output folder), as ./trpo train
//           runs it; wall_s is the training time the learner records (wall_seconds of
//           progress.csv's last row: first request to last iteration written), env_steps
//           its environment steps. The whole launch (start-up and shut-down included) is
//           printed beside it.
//   limit   env_steps / (raw MuJoCo env steps per CPU second of one core x the cores):
//           the time stepping the physics alone would take on all cores. The raw rate is
//           `./trpo bench sampler`'s (mj_step x frame skip replaying a sampler batch),
//           measured before and after the training; the faster of the two counts (the
//           machine may be shared, and interference only slows a run down).
// Last line: BENCH train task=<T> env_steps=<n> wall_s=<x> limit_s=<x> ratio=<limit/wall>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "command_line.h"
#include "ros_harness.h"

namespace {

using bench::Clock;
using bench::fail;
using bench::secondsSince;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Value of `key=` on the BENCH line of a benchmark's output; fails if absent.
double benchValue(const std::string& output, const std::string& key) {
  const std::size_t line = output.rfind("BENCH ");
  const std::size_t at = line == std::string::npos ? line : output.find(" " + key + "=", line);
  if (at == std::string::npos) fail("no " + key + " in the benchmark output:\n" + output);
  return std::stod(output.substr(at + key.size() + 2));
}

// Raw env steps per CPU second of one core, from bench_sampler.
double rawStepsPerSecond(bench::Children* children, const std::string& task,
                         const std::string& log) {
  const pid_t pid = children->start(
      {bench::besideMe("bench_sampler"), "--task", task, "--steps", "20000", "--repeats", "3"}, log);
  if (children->wait(pid, 600.0) != 0) fail("bench_sampler failed (log " + log + ")");
  return benchValue(readFile(log), "raw_steps_per_s");
}

// The last row's fields of a progress.csv, by column name.
std::vector<std::pair<std::string, std::string>> lastRow(const std::string& path) {
  std::ifstream in(path);
  std::string header, line, last;
  std::getline(in, header);
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  std::vector<std::pair<std::string, std::string>> row;
  std::stringstream names(header), values(last);
  std::string name, value;
  while (std::getline(names, name, ',') && std::getline(values, value, ',')) row.emplace_back(name, value);
  return row;
}

std::string field(const std::vector<std::pair<std::string, std::string>>& row, const std::string& name) {
  for (const auto& [key, value] : row) {
    if (key == name) return value;
  }
  fail("progress.csv has no column " + name);
}

}  // namespace

int main(int argc, char** argv) {
  namespace tools = trpo_ros::tools;
  std::string task = "hopper";
  int iterations = 100;
  int workers = 2;
  int seed = 0;
  bool overlap = true;
  tools::po::options_description options("options");
  options.add_options()
      ("task", tools::po::value(&task)->default_value(task), "task (config/<task>.yaml)")
      ("iterations", tools::po::value(&iterations)->default_value(iterations), "iterations, >= 1")
      ("workers", tools::po::value(&workers)->default_value(workers), "rollout nodes, >= 1")
      ("seed", tools::po::value(&seed)->default_value(seed), "seed, >= 0")
      ("overlap", tools::po::value(&overlap)->default_value(overlap), "~overlap_value_fit, 0 or 1");
  tools::parseOrExit("bench train", "usage: ./trpo bench train [--task T] [--iterations N] "
                     "[--workers W] [--seed S] [--overlap 0|1]\n", [&] {
    tools::parseCommandLine(argc, argv, options, "usage: ./trpo bench train [OPTIONS]\n");
    tools::requireAtLeast("--iterations", iterations, 1);
    tools::requireAtLeast("--workers", workers, 1);
    tools::requireAtLeast("--seed", seed, 0);
  });
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());

  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("bench_train_" + std::to_string(::getpid()));
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  bench::Children children;
  const double raw_before = rawStepsPerSecond(&children, task, (folder / "sampler_before.log").string());

  // roslaunch starts its own master on the private port; ROS tools are Python scripts of
  // /usr/bin (a pyenv python3 first on PATH lacks their modules).
  bench::usePrivateMasterPort();
  const char* path = std::getenv("PATH");
  ::setenv("PATH", (std::string("/usr/bin:") + (path ? path : "")).c_str(), 1);
  const std::string output = (folder / "run").string();
  const Clock::time_point launch_start = Clock::now();
  const pid_t launch = children.start(
      {"roslaunch", "trpo_ros", "train.launch", "task:=" + task, "workers:=" + std::to_string(workers),
       "iterations:=" + std::to_string(iterations), "seed:=" + std::to_string(seed),
       "output:=" + output, "auto:=true", "rviz:=false",
       std::string("overlap_value_fit:=") + (overlap ? "true" : "false")},
      (folder / "train.log").string());
  const int status = children.wait(launch, 3600.0);
  const double launch_seconds = secondsSince(launch_start);
  if (status != 0) fail("roslaunch train.launch ended with status " + std::to_string(status) +
                        " (log " + (folder / "train.log").string() + ")");
  const auto row = lastRow(output + "/progress.csv");
  if (std::stoi(field(row, "iteration")) != iterations) {
    fail("training stopped at iteration " + field(row, "iteration") + " of " + std::to_string(iterations));
  }
  const double env_steps = std::stod(field(row, "env_steps"));
  const double wall = std::stod(field(row, "wall_seconds"));

  const double raw_after = rawStepsPerSecond(&children, task, (folder / "sampler_after.log").string());
  const double raw = std::max(raw_before, raw_after);
  const double limit = env_steps / (raw * cores);
  std::printf("task %s, %d workers, %d iterations, seed %d, overlap_value_fit %d: %.0f env steps in "
              "%.2f s of training (%.2f s for the whole launch)\n",
              task.c_str(), workers, iterations, seed, overlap ? 1 : 0, env_steps, wall,
              launch_seconds);
  std::printf("raw MuJoCo %.0f env steps per CPU s per core (before %.0f, after %.0f) x %u cores: "
              "limit %.2f s; load average now %s\n",
              raw, raw_before, raw_after, cores, limit, bench::loadAverage().c_str());
  std::printf("last iteration: mean_return %s, sampling_seconds %s, update_seconds %s\n",
              field(row, "mean_return").c_str(), field(row, "sampling_seconds").c_str(),
              field(row, "update_seconds").c_str());
  std::filesystem::remove_all(folder);
  std::printf("BENCH train task=%s env_steps=%.0f wall_s=%.2f limit_s=%.2f ratio=%.3f\n", task.c_str(),
              env_steps, wall, limit, limit / wall);
  return 0;
}
