#pragma once
/// @file training_parameters.h
/// The training knobs of config/<task>.yaml, in ONE table that both readers use: the
/// learner node (LearnerRos::readSettings, from the ROS parameter server) and the
/// in-process experiment (setExperimentParameter, from "KEY=VALUE" text). A knob added
/// here reaches both; test/sim/training_parameters_test.cpp fails for a config key that
/// is neither in the table nor in transportParameterNames().
///
/// Names are the config's nested keys joined by '/' ("trpo/max_kl", "vine/trunks").

#include <string>
#include <vector>

#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/trainer.h"
#include "trpo_ros/sim/samplers.h"

namespace trpo_ros {

/// The knobs shared by the learner and the experiment (config/hopper.yaml documents each;
/// the defaults below apply to a key the config leaves out).
struct TrainingParameters {
  /// total_steps: budget in environment steps when iterations is 0 (the learner runs
  /// ceil(total_steps / steps per iteration) iterations; an experiment runs until the
  /// steps it counted reach total_steps).
  double total_steps = 1e6;
  /// iterations: > 0: this many iterations; 0: from total_steps.
  int iterations = 0;
  /// policy/hidden_sizes, initial_log_std, output_scale, observation_clip (defaults of
  /// policy.h). The distribution and the sizes are not knobs: they come from the task.
  PolicyArchitecture policy;
  /// batch_steps: single-path environment steps per iteration, all workers together.
  int batch_steps = 25000;
  /// vine/trunks, trunk_length, q_values, actions_per_state, rollout_length (defaults of
  /// samplers.h, the paper's Table 2). gamma, seed and worker_id are not knobs: a run
  /// sets them from gamma and its own seed and worker.
  VineSettings vine;
  /// gamma, gae_lambda, standardize_advantages, normalize_observations,
  /// normalize_as_sampled, reward_normalization/..., trpo/..., value_function/...
  /// (defaults of trainer.h, reward_normalizer.h and trpo.h).
  TrainerSettings trainer;
};

/// Calls `visit(name, field)` once for every knob of `p`, in the order of
/// config/hopper.yaml, with `name` a `const char*` and `field` one of double*, int*,
/// bool*, std::vector<int>* or, for "trpo/step_rule" only, StepRule*.
template <typename Visitor>
void forEachTrainingParameter(TrainingParameters* p, Visitor&& visit) {
  visit("total_steps", &p->total_steps);
  visit("iterations", &p->iterations);

  visit("policy/hidden_sizes", &p->policy.hidden_sizes);
  visit("policy/initial_log_std", &p->policy.initial_log_std);
  visit("policy/output_scale", &p->policy.output_scale);
  visit("policy/observation_clip", &p->policy.observation_clip);
  visit("orthogonal_init", &p->trainer.orthogonal_init);

  visit("batch_steps", &p->batch_steps);

  visit("vine/trunks", &p->vine.num_trunks);
  visit("vine/trunk_length", &p->vine.trunk_length);
  visit("vine/q_values", &p->vine.q_values_per_batch);
  visit("vine/actions_per_state", &p->vine.actions_per_state);
  visit("vine/rollout_length", &p->vine.rollout_length);

  TrainerSettings& t = p->trainer;
  visit("gamma", &t.gamma);
  visit("gae_lambda", &t.gae_lambda);
  visit("standardize_advantages", &t.standardize_advantages);
  visit("normalize_observations", &t.normalize_observations);
  visit("normalize_as_sampled", &t.normalize_as_sampled);
  visit("reward_normalization/enabled", &t.reward_normalization.enabled);
  visit("reward_normalization/gamma", &t.reward_normalization.gamma);
  visit("reward_normalization/clip", &t.reward_normalization.clip);

  // The one knob that is not a number: a name in the config (trpo, natural_gradient,
  // empirical_fisher, max_kl). The learner parses it (parseStepRule, learner_ros.cpp);
  // an experiment's algorithm decides the step rule, so setExperimentParameter accepts
  // the key and ignores its value.
  visit("trpo/step_rule", &t.trpo.step_rule);
  visit("trpo/max_kl", &t.trpo.max_kl);
  visit("trpo/cg_iterations", &t.trpo.cg_iterations);
  visit("trpo/cg_residual_tol", &t.trpo.cg_residual_tol);
  visit("trpo/damping", &t.trpo.damping);
  visit("trpo/fvp_subsample", &t.trpo.fvp_subsample);
  visit("trpo/fvp_threads", &t.trpo.fvp_threads);
  visit("trpo/backtrack_ratio", &t.trpo.backtrack_ratio);
  visit("trpo/max_backtracks", &t.trpo.max_backtracks);
  visit("trpo/natural_step_size", &t.trpo.natural_step_size);

  visit("value_function/hidden_sizes", &t.value_function.hidden_sizes);
  visit("value_function/epochs", &t.value_function.epochs);
  visit("value_function/minibatch_size", &t.value_function.minibatch_size);
  visit("value_function/learning_rate", &t.value_function.learning_rate);
  visit("value_function/threads", &t.value_function.threads);
}

/// The learner's parameters that are not training knobs but say how a run is carried
/// out (timeout, max_request_steps, workers, output, auto, mode, task, seed,
/// task_file, task_directory). The learner reads each itself; setExperimentParameter accepts and
/// ignores them (an experiment sets its own).
const std::vector<std::string>& transportParameterNames();

}  // namespace trpo_ros
