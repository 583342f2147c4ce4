// Where does the randomised hopper's friction failure come from? (docs/results.md,
// "Robustness to the real robot"). Three direct measurements with the library itself:
//  1. the contact the evaluator's friction_scale cell makes (per-geom friction and the
//     foot-floor contact's friction after MuJoCo's max rule), after several resets;
//  2. the same numbers in the training environment (the task's own draw);
//  3. the policy's mean-action returns in the training task's own distribution (every
//     term drawn as in training), binned by the drawn friction scale, and with every term
//     drawn as in training except friction fixed at 1.0, 1.2, 1.4.
// Build and run: see run.sh beside this file.
#include <mujoco/mujoco.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/robustness_evaluation.h"
#include "trpo_ros/sim/task_file.h"

using namespace trpo_ros;

namespace {

int geom(const Environment& e, const char* name) { return mj_name2id(e.model(), mjOBJ_GEOM, name); }

// Friction of the floor and foot geoms and of the first foot-floor contact of a short rollout.
void printContact(Environment* env, StochasticPolicy& actor, const char* label) {
  const int floor = geom(*env, "floor"), foot = geom(*env, "foot_geom");
  std::printf("%s: floor %.4g %.4g %.4g, foot %.4g %.4g %.4g", label,
              env->model()->geom_friction[3 * floor], env->model()->geom_friction[3 * floor + 1],
              env->model()->geom_friction[3 * floor + 2], env->model()->geom_friction[3 * foot],
              env->model()->geom_friction[3 * foot + 1], env->model()->geom_friction[3 * foot + 2]);
  Eigen::VectorXd action(actor.actionSize());
  for (int s = 0; s < 100; ++s) {
    const mjData* d = env->data();
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& k = d->contact[c];
      if ((k.geom1 == floor && k.geom2 == foot) || (k.geom1 == foot && k.geom2 == floor)) {
        std::printf("; foot-floor contact (step %d): dim %d friction %.4g %.4g %.4g\n", s, k.dim,
                    k.friction[0], k.friction[1], k.friction[2]);
        return;
      }
    }
    actor.meanAction(env->observation(), action);
    if (env->step(action).done()) break;
  }
  std::printf("; no foot-floor contact in 100 steps\n");
}

struct Episode {
  double friction, ret;
  int steps;
  bool fell;
};

Episode run(Environment* env, StochasticPolicy& actor, std::uint64_t seed, std::uint64_t e) {
  env->seed(seed, e);
  env->reset();
  Episode out{env->model()->geom_friction[3 * geom(*env, "floor")], 0.0, 0, false};
  Eigen::VectorXd action(actor.actionSize());
  while (true) {
    actor.meanAction(env->observation(), action);
    const StepResult r = env->step(action);
    out.ret += r.reward;
    ++out.steps;
    if (r.done()) {
      out.fell = r.terminated;
      return out;
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: friction_probe POLICY TASK_FILE EPISODES\n");
    return 2;
  }
  const PolicyFileContents policy = loadPolicyFile(argv[1]);
  const Task task = loadTaskFile(argv[2]);
  const int episodes = std::stoi(argv[3]);
  StochasticPolicy actor = makePolicy(policy);
  const double nominal_floor = 1.0;  // urdf/hopper.xml: floor 1, foot 2, the rest 0.9

  // 1. The evaluator's cell (the task's terms replaced by a fixed friction scale).
  for (double scale : {1.2, 1.4}) {
    WorldPerturbation world;
    world.friction_scale = scale;
    EnvironmentSettings settings;
    settings.task_definition = perturbedTask(task, world);
    Environment env(settings);
    for (int reset = 0; reset < 3; ++reset) {
      env.seed(0, static_cast<std::uint64_t>(reset));
      env.reset();
      char label[64];
      std::snprintf(label, sizeof(label), "evaluator x%.1f reset %d", scale, reset);
      printContact(&env, actor, label);
    }
  }
  // 2. Training's own draw.
  {
    EnvironmentSettings settings;
    settings.task_definition = task;
    Environment env(settings);
    for (int reset = 0; reset < 3; ++reset) {
      env.seed(1, static_cast<std::uint64_t>(reset));
      env.reset();
      char label[64];
      std::snprintf(label, sizeof(label), "training draw reset %d (scale %.3f)", reset,
                    env.model()->geom_friction[3 * geom(env, "floor")] / nominal_floor);
      printContact(&env, actor, label);
    }
  }
  // 3a. Returns in the training distribution, by friction bin.
  {
    EnvironmentSettings settings;
    settings.task_definition = task;
    Environment env(settings);
    std::map<int, std::vector<Episode>> bins;  // bin b: scale in [0.5 + 0.1 b, 0.6 + 0.1 b)
    for (int e = 0; e < episodes; ++e) {
      const Episode ep = run(&env, actor, 7, static_cast<std::uint64_t>(e));
      bins[static_cast<int>((ep.friction / nominal_floor - 0.5) / 0.1)].push_back(ep);
    }
    std::printf("training distribution, %d mean-action episodes (seed 7), by drawn friction scale:\n",
                episodes);
    std::printf("  scale        episodes  mean_return  falls  mean_steps\n");
    for (const auto& [b, list] : bins) {
      double ret = 0.0, steps = 0.0;
      int falls = 0;
      for (const Episode& ep : list) {
        ret += ep.ret;
        steps += ep.steps;
        falls += ep.fell;
      }
      std::printf("  [%.1f, %.1f)  %8zu  %11.1f  %5d  %10.1f\n", 0.5 + 0.1 * b, 0.6 + 0.1 * b,
                  list.size(), ret / list.size(), falls, steps / list.size());
    }
  }
  // 3b. Every training term drawn, friction fixed.
  for (double scale : {1.0, 1.2, 1.4}) {
    Task fixed = task;
    bool found = false;
    for (RandomizationTerm& term : fixed.robustness.randomization) {
      if (term.quantity == RandomizedQuantity::kGeomFriction) {
        term.low = term.high = scale;
        found = true;
      }
    }
    if (!found) {
      RandomizationTerm term;
      term.quantity = RandomizedQuantity::kGeomFriction;
      term.low = term.high = scale;
      term.key = "probe friction";
      fixed.robustness.randomization.push_back(term);
    }
    EnvironmentSettings settings;
    settings.task_definition = fixed;
    Environment env(settings);
    double ret = 0.0, steps = 0.0;
    int falls = 0;
    const int n = episodes / 4;
    for (int e = 0; e < n; ++e) {
      const Episode ep = run(&env, actor, 7, static_cast<std::uint64_t>(e));
      ret += ep.ret;
      steps += ep.steps;
      falls += ep.fell;
    }
    std::printf("training terms, friction fixed x%.1f: %d episodes, mean return %.1f, falls %d, mean steps %.1f\n",
                scale, n, ret / n, falls, steps / n);
  }
  return 0;
}
