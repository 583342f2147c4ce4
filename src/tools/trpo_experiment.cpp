/// @file trpo_experiment.cpp
/// `trpo_experiment`: one run of the paper's section 8.1 comparison (one task, one
/// algorithm, one seed), in-process, without ROS. The TRPO variants train with the same
/// Trainer (core/trainer.h) and samplers (sim/samplers.h) as the learner and rollout
/// nodes; the settings keys are the learner's (config/<task>.yaml flattened with '/',
/// given as --param KEY=VALUE; scripts/paper_experiments.py passes a config file's).
/// See sim/experiment.h for what each algorithm does and what is counted.
///
///   trpo_experiment --task cartpole --algorithm single_path --seed 0 --out DIR (or --output)
///       [--iterations N | --steps S] [--natural-step X] [--eval-episodes N]
///       [--eval-every N] [--param KEY=VALUE ...] [--task-file FILE] [--save-policy FILE]
///
/// Writes DIR/progress.csv (the learner's columns plus eval_return), one row per
/// iteration; while running the file is DIR/progress.csv.partial, renamed when the budget
/// is spent, so a progress.csv always holds a complete run. --save-policy FILE writes the
/// trained policy as a policy file (TRPO algorithms), for `./trpo deploy --policy FILE`.
/// Exit 0 on success, 2 on bad arguments (before anything runs), 1 on a failure during
/// the run.

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "command_line.h"
#include "tool_main.h"
#include "trpo_ros/sim/experiment.h"
#include "trpo_ros/sim/task.h"

namespace {

using trpo_ros::Experiment;
using trpo_ros::ExperimentRow;
using trpo_ros::ExperimentSettings;
using trpo_ros::joinNames;

constexpr char kUsage[] =
    "usage: trpo_experiment --task TASK --algorithm ALGORITHM --out DIR [--seed N]\n"
    "         [--iterations N | --steps S] [--natural-step X] [--eval-episodes N]\n"
    "         [--eval-every N] [--param KEY=VALUE ...] [--task-file FILE]\n"
    "         [--save-policy FILE]\n"
    "  ALGORITHM: single_path, vine, natural_gradient, empirical_fisher, max_kl, cem, cma_es\n"
    "  KEY: a learner parameter (config/<task>.yaml, nested keys joined by '/', e.g.\n"
    "       batch_steps, trpo/max_kl, vine/trunks), cem/..., cma_es/..., continue_episodes\n"
    "       or workers (sim/experiment.h)\n";

using trpo_ros::tools::BadArguments;


struct Options {
  ExperimentSettings settings;
  std::string out;
  std::string policy_file;  ///< --save-policy: the trained policy, as the learner's policy.trpo
};

Options parse(int argc, char** argv) {
  namespace po = trpo_ros::tools::po;
  Options o;
  std::vector<std::string> params;
  int iterations = 0, eval_episodes = o.settings.eval_episodes, eval_every = o.settings.eval_every;
  long long seed = 0;
  double steps = -1.0, natural_step = -1.0;
  po::options_description options("options");
  options.add_options()
      ("task", po::value(&o.settings.task), "a built-in task")
      ("task-file", po::value(&o.settings.task_file), "a task file (YAML), instead of --task")
      ("algorithm", po::value(&o.settings.algorithm), "the algorithm")
      ("seed", po::value(&seed)->default_value(0), "seed, >= 0")
      ("out", po::value(&o.out), "output folder")
      ("output", po::value(&o.out), "the same as --out")
      ("iterations", po::value(&iterations), "iterations, >= 1")
      ("steps", po::value(&steps), "environment steps instead of --iterations, > 0")
      ("natural-step", po::value(&natural_step), "natural_gradient's fixed step, > 0")
      ("eval-episodes", po::value(&eval_episodes)->default_value(eval_episodes), "evaluation episodes, >= 1")
      ("eval-every", po::value(&eval_every)->default_value(eval_every), "iterations between evaluations, >= 1")
      ("param", po::value(&params)->composing(), "KEY=VALUE, a learner parameter (repeatable)")
      ("save-policy", po::value(&o.policy_file), "write the trained policy file here");
  const po::variables_map given = trpo_ros::tools::parseCommandLine(argc, argv, options, kUsage);
  const bool have_task = given.count("task") || given.count("task-file");
  const bool have_algorithm = given.count("algorithm") > 0;
  trpo_ros::tools::requireAtLeast("--seed", seed, 0LL);
  o.settings.seed = static_cast<std::uint64_t>(seed);
  if (given.count("iterations")) trpo_ros::tools::requireAtLeast("--iterations", iterations, 1);
  if (given.count("steps")) trpo_ros::tools::requirePositive("--steps", steps);
  if (given.count("natural-step")) trpo_ros::tools::requirePositive("--natural-step", natural_step);
  trpo_ros::tools::requireAtLeast("--eval-episodes", eval_episodes, 1);
  trpo_ros::tools::requireAtLeast("--eval-every", eval_every, 1);
  o.settings.eval_episodes = eval_episodes;
  o.settings.eval_every = eval_every;
  if (given.count("out") && given.count("output")) throw BadArguments("give --out or --output, not both");
  if (!have_task) throw BadArguments("--task is required; one of: " + joinNames(trpo_ros::taskNames()));
  const std::vector<std::string> tasks = trpo_ros::taskNames();
  if (o.settings.task_file.empty() &&
      std::find(tasks.begin(), tasks.end(), o.settings.task) == tasks.end()) {
    throw BadArguments("unknown task '" + o.settings.task + "'; known: " + joinNames(tasks));
  }
  const std::vector<std::string>& algorithms = trpo_ros::experimentAlgorithms();
  if (!have_algorithm) throw BadArguments("--algorithm is required; one of: " + joinNames(algorithms));
  if (std::find(algorithms.begin(), algorithms.end(), o.settings.algorithm) == algorithms.end()) {
    throw BadArguments("unknown algorithm '" + o.settings.algorithm + "'; known: " +
                       joinNames(algorithms));
  }
  if (o.out.empty()) throw BadArguments("--out DIR is required");
  if (!o.policy_file.empty() && trpo_ros::isDerivativeFree(o.settings.algorithm)) {
    throw BadArguments("--save-policy is for the TRPO algorithms (" + o.settings.algorithm +
                       " searches parameters)");
  }
  if (iterations > 0 && steps > 0) throw BadArguments("give --iterations or --steps, not both");
  if (natural_step > 0 && o.settings.algorithm != "natural_gradient") {
    throw BadArguments("--natural-step is for --algorithm natural_gradient only");
  }
  try {
    for (const std::string& p : params) {
      const auto equals = p.find('=');
      if (equals == std::string::npos || equals == 0) {
        throw BadArguments("--param needs KEY=VALUE, got '" + p + "'");
      }
      trpo_ros::setExperimentParameter(p.substr(0, equals), p.substr(equals + 1), &o.settings);
    }
  } catch (const std::invalid_argument& error) {
    throw BadArguments(error.what());
  }
  if (iterations > 0) o.settings.iterations = iterations;
  if (steps > 0) {
    o.settings.total_steps = steps;
    o.settings.iterations = 0;
  }
  if (natural_step > 0) o.settings.trainer.trpo.natural_step_size = natural_step;
  return o;
}

void makeDirectories(const std::string& path) {
  for (std::size_t slash = path.find('/', 1);; slash = path.find('/', slash + 1)) {
    const std::string prefix = path.substr(0, slash);
    if (::mkdir(prefix.c_str(), 0755) != 0 && errno != EEXIST) {
      throw BadArguments("cannot create output folder " + prefix);
    }
    if (slash == std::string::npos) return;
  }
}

int run(const Options& o) {
  std::unique_ptr<Experiment> experiment;
  try {
    experiment = std::make_unique<Experiment>(o.settings);
  } catch (const std::invalid_argument& error) {
    throw BadArguments(error.what());
  }
  makeDirectories(o.out);
  if (!o.policy_file.empty()) {
    // Refused before training rather than after it: the folder the policy goes to.
    const std::filesystem::path folder =
        std::filesystem::absolute(o.policy_file).parent_path();
    if (!std::filesystem::is_directory(folder)) {
      throw BadArguments("--save-policy " + o.policy_file + ": no folder " + folder.string());
    }
  }
  const std::string partial = o.out + "/progress.csv.partial";
  const std::string final_path = o.out + "/progress.csv";
  std::ofstream csv(partial, std::ios::trunc);
  if (!csv) throw BadArguments("cannot write " + partial);
  const ExperimentSettings& s = experiment->settings();
  std::cout << "trpo_experiment: "
            << (s.task_file.empty() ? "task " + s.task : "task file " + s.task_file) << ", algorithm " << s.algorithm << ", seed "
            << s.seed << ", " << experiment->numParameters() << " parameters, budget "
            << (s.iterations > 0 ? std::to_string(s.iterations) + " iterations"
                                 : std::to_string(static_cast<long long>(s.total_steps)) + " steps")
            << ", output " << final_path << std::endl;
  csv << trpo_ros::experimentProgressHeader() << '\n';
  double last_eval = 0.0;
  std::int64_t divergences = 0;
  while (!experiment->done()) {
    const ExperimentRow row = experiment->step();
    if (experiment->divergences() > divergences) {
      std::fprintf(stderr,
                   "trpo_experiment: warning: %lld step(s) of iteration %llu diverged (MuJoCo "
                   "found a bad number and reset the simulation): those episodes end there "
                   "with reward 0; a model that blows up needs a smaller timestep or softer "
                   "gains\n",
                   static_cast<long long>(experiment->divergences() - divergences),
                   static_cast<unsigned long long>(row.result.iteration));
      divergences = experiment->divergences();
    }
    csv << trpo_ros::experimentProgressLine(row);
    csv.flush();
    last_eval = row.eval_return;
    std::printf("iter %4llu  steps %10llu  return %10.2f  eval %10.2f  kl %.4f  %.1f s\n",
                static_cast<unsigned long long>(row.result.iteration),
                static_cast<unsigned long long>(row.result.env_steps), row.result.mean_return,
                row.eval_return, row.result.trpo.mean_kl, row.wall_seconds);
    std::fflush(stdout);
  }
  csv.close();
  if (!csv || std::rename(partial.c_str(), final_path.c_str()) != 0) {
    std::cerr << "trpo_experiment: could not finish " << final_path << std::endl;
    return 1;
  }
  if (!o.policy_file.empty()) {
    trpo_ros::savePolicyFile(o.policy_file, experiment->policyFile());
    std::cout << "policy saved to " << o.policy_file << std::endl;
  }
  std::printf("final eval_return %.6f after %llu iterations, %llu env steps\n", last_eval,
              static_cast<unsigned long long>(experiment->iteration()),
              static_cast<unsigned long long>(experiment->envSteps()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return trpo_ros::tools::toolMain("trpo_experiment", kUsage,
                                   [&] { return run(parse(argc, argv)); });
}
