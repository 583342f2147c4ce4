/// @file trpo_evaluate.cpp
/// usage: ./trpo evaluate --policy FILE --sweep KEY=LOW:HIGH:N [--sweep ...]
///          [--task-file FILE] [--episodes N] [--seed S] [--threads N] [--product]
///          [--push-body BODY] [--out DIR] [--no-plot] [--title TEXT]
///
/// `trpo_evaluate`: a trained policy's mean-action return in worlds that are not its
/// model, over a grid of perturbations (sim/robustness_grid.h, sim/robustness_evaluation.h),
/// in-process on every core, without ROS. KEY: mass_scale, friction_scale, motor_strength
/// (scales, nominal 1), action_delay (s), observation_noise (a level of the tool kits'
/// per-type scales), push (m/s); each swept alone around the nominal cell, or with
/// --product every combination. Each key's meaning and units:
/// `./trpo env rosrun trpo_ros trpo_evaluate --help`.
///
/// Writes DIR/robustness.csv (one line per cell; DIR defaults to the policy's folder) and
/// DIR/robustness.png (scripts/plot_robustness.py), prints a progress line per cell and
/// last the worst cell. Exit 0 on success, 2 on bad arguments (before anything runs), 1
/// on a failure during the run.

#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "tool_main.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/sim/robustness_evaluation.h"
#include "trpo_ros/sim/task_file.h"

extern char** environ;

namespace {

using trpo_ros::tools::BadArguments;

constexpr char kUsage[] =
    "usage: trpo_evaluate --policy FILE --sweep KEY=LOW:HIGH:N [--sweep ...]\n"
    "         [--task-file FILE] [--episodes N] [--seed S] [--threads N] [--product]\n"
    "         [--push-body BODY] [--out DIR] [--no-plot] [--title TEXT]\n"
    "  Mean-action returns of the policy over a grid of worlds: each KEY swept alone\n"
    "  (N values from LOW to HIGH) with the others nominal, plus the nominal cell;\n"
    "  --product: every combination instead. KEY (nominal value):\n"
    "    mass_scale (1)         every body's mass and inertia x value\n"
    "    friction_scale (1)     every geom's sliding friction x value\n"
    "    motor_strength (1)     every actuator's gear x value\n"
    "    action_delay (0)       s before a command takes effect (resolved to MuJoCo steps)\n"
    "    observation_noise (0)  level x uniform sensor noise of the tool kits' scales:\n"
    "                           joint position 0.01 rad|m, joint velocity 7.5 % of the\n"
    "                           entry's clip (1.5 rad/s|m/s without one), base linear\n"
    "                           velocity 0.1 m/s, angular velocity 0.2 rad/s, orientation\n"
    "                           0.05, height 0.01 m, tilt 0.05 rad\n"
    "    push (0)               m/s: velocity kicks of the root body (--push-body), U(-v, v)\n"
    "                           per horizontal axis, every 2 s\n"
    "  Scales are > 0, the others >= 0; every knob at most 100 (action_delay: 1 s).\n"
    "  --task-file: the task (default: the built-in task of the policy's name); its own\n"
    "  randomization, noise, delay and pushes are replaced by each cell's.\n"
    "  --episodes N per cell (default 10); episode e of every cell starts from the same\n"
    "  state (seed S, stream e; default seed 0): results do not depend on --threads\n"
    "  (default: every core). Writes DIR/robustness.csv and DIR/robustness.png (DIR:\n"
    "  --out, default the policy's folder) and prints the worst cell.\n";

// Said only when it happened: episodes whose simulation blew up are no robot's falls.
std::string diverged(const trpo_ros::CellResult& r) {
  return r.diverged == 0 ? ""
                         : "  (" + std::to_string(r.diverged) +
                               " diverged: MuJoCo reset the simulation; no robot's motion)";
}

double parseNumber(const std::string& option, const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value)) {
    throw BadArguments(option + " needs a number, got '" + text + "'");
  }
  return value;
}

int parseCount(const std::string& option, const std::string& text) {
  const double value = parseNumber(option, text);
  if (value < 1 || value != std::floor(value) || value > std::numeric_limits<int>::max()) {
    throw BadArguments(option + " must be an integer >= 1, got '" + text + "'");
  }
  return static_cast<int>(value);
}

struct Options {
  std::string policy_file;
  std::string task_file;
  std::vector<trpo_ros::Sweep> sweeps;
  bool product = false;
  trpo_ros::GridEvaluation evaluation;
  std::string out;
  bool plot = true;
  std::string title;
};

Options parse(int argc, char** argv) {
  Options o;
  o.evaluation.episodes = 10;
  o.evaluation.threads = std::max(1u, std::thread::hardware_concurrency());
  for (int i = 1; i < argc; ++i) {
    const std::string option = argv[i];
    if (option == "-h" || option == "--help") {
      std::cout << kUsage;
      std::exit(0);
    }
    if (option == "--product") {
      o.product = true;
      continue;
    }
    if (option == "--no-plot") {
      o.plot = false;
      continue;
    }
    if (i + 1 >= argc) throw BadArguments(option + " needs a value");
    const std::string value = argv[++i];
    if (option == "--policy") {
      o.policy_file = value;
    } else if (option == "--task-file") {
      o.task_file = value;
    } else if (option == "--sweep") {
      try {
        o.sweeps.push_back(trpo_ros::parseSweep(value));
      } catch (const std::invalid_argument& error) {
        throw BadArguments(error.what());
      }
    } else if (option == "--episodes") {
      o.evaluation.episodes = parseCount(option, value);
    } else if (option == "--seed") {
      const double seed = parseNumber(option, value);
      if (seed < 0 || seed != std::floor(seed)) throw BadArguments("--seed must be an integer >= 0");
      o.evaluation.seed = static_cast<std::uint64_t>(seed);
    } else if (option == "--threads") {
      o.evaluation.threads = parseCount(option, value);
    } else if (option == "--push-body") {
      o.evaluation.push_body = value;
    } else if (option == "--out" || option == "--output") {
      o.out = value;
    } else if (option == "--title") {
      o.title = value;
    } else {
      throw BadArguments("unknown option '" + option + "'");
    }
  }
  if (o.policy_file.empty()) throw BadArguments("--policy FILE is required");
  if (o.sweeps.empty()) {
    throw BadArguments("at least one --sweep KEY=LOW:HIGH:N is required; KEY: " +
                       trpo_ros::joinNames(trpo_ros::sweepKeys()));
  }
  if (o.out.empty()) {
    o.out = std::filesystem::absolute(o.policy_file).parent_path().string();
  }
  return o;
}

std::string describe(const trpo_ros::GridCell& cell) {
  if (cell.swept == "nominal") return "nominal";
  std::string text;
  char buffer[64];
  for (const std::string& key : trpo_ros::sweepKeys()) {
    const double value = cell.world.get(key);
    if (value == trpo_ros::WorldPerturbation().get(key)) continue;
    std::snprintf(buffer, sizeof(buffer), "%s%s=%g", text.empty() ? "" : " ", key.c_str(), value);
    text += buffer;
  }
  return text;
}

/// Runs scripts/plot_robustness.py; false (with the reason printed) if it fails.
bool plot(const std::string& csv, const std::string& png, const std::string& title) {
  const std::string script = std::string(TRPO_SOURCE_DIR) + "/scripts/plot_robustness.py";
  std::vector<std::string> args = {"/usr/bin/python3", script, csv, png};
  if (!title.empty()) {
    args.push_back("--title");
    args.push_back(title);
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
    std::cerr << "trpo_evaluate: cannot run " << argv[0] << std::endl;
    return false;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::cerr << "trpo_evaluate: " << script << " failed; " << csv << " is written, " << png
              << " is not" << std::endl;
    return false;
  }
  return true;
}

int run(const Options& o) {
  trpo_ros::PolicyFileContents policy;
  trpo_ros::Task task;
  std::vector<trpo_ros::GridCell> cells;
  try {
    policy = trpo_ros::loadPolicyFile(o.policy_file);
    task = trpo_ros::resolveTask(policy.task, o.task_file);
    trpo_ros::checkPolicyFitsTask(policy, task);
    cells = trpo_ros::robustnessGrid(o.sweeps, o.product);
  } catch (const std::invalid_argument& error) {
    throw BadArguments(error.what());
  }
  if (!std::filesystem::is_directory(o.out)) {
    std::error_code error;
    std::filesystem::create_directories(o.out, error);
    if (error) throw BadArguments("cannot create output folder " + o.out + ": " + error.message());
  }
  const std::string csv_path = o.out + "/robustness.csv";
  const std::string png_path = o.out + "/robustness.png";
  std::printf("trpo_evaluate: policy %s (task %s), %zu cells x %d episodes, seed %llu, %d threads\n",
              o.policy_file.c_str(), task.name.c_str(), cells.size(), o.evaluation.episodes,
              static_cast<unsigned long long>(o.evaluation.seed), o.evaluation.threads);
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  std::size_t done = 0;
  const std::vector<trpo_ros::CellResult> results = trpo_ros::evaluateGrid(
      policy, task, cells, o.evaluation,
      [&](std::size_t i, const trpo_ros::CellResult& r) {
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("[%3zu/%zu] %-40s mean %9.2f  std %8.2f  falls %d/%zu  %.1f s%s\n", ++done,
                    cells.size(), describe(cells[i]).c_str(), r.mean(), r.std(), r.falls,
                    r.returns.size(), seconds, diverged(r).c_str());
        std::fflush(stdout);
      });
  {
    const std::string partial = csv_path + ".partial";
    std::ofstream csv(partial, std::ios::trunc);
    csv << trpo_ros::robustnessCsv(cells, results);
    csv.close();
    if (!csv || std::rename(partial.c_str(), csv_path.c_str()) != 0) {
      std::cerr << "trpo_evaluate: could not write " << csv_path << std::endl;
      return 1;
    }
  }
  std::printf("wrote %s\n", csv_path.c_str());
  bool plotted = true;
  if (o.plot) {
    plotted = plot(csv_path, png_path, o.title.empty() ? task.name : o.title);
    if (plotted) std::printf("wrote %s\n", png_path.c_str());
  }
  std::vector<double> means;
  for (const trpo_ros::CellResult& r : results) means.push_back(r.mean());
  const std::size_t worst = trpo_ros::worstCell(means);
  const double nominal = means.front();
  std::printf("nominal: mean %.2f (%d episodes, %d falls)\n", nominal, o.evaluation.episodes,
              results.front().falls);
  std::printf("worst cell %zu: %s: mean %.2f = %.1f %% of nominal (%d episodes, %d falls)%s\n",
              worst, describe(cells[worst]).c_str(), means[worst],
              nominal != 0.0 ? 100.0 * means[worst] / nominal : std::nan(""),
              o.evaluation.episodes, results[worst].falls, diverged(results[worst]).c_str());
  return plotted ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return trpo_ros::tools::toolMain("trpo_evaluate", kUsage,
                                   [&] { return run(parse(argc, argv)); });
}
