#pragma once
/// @file progress_csv.h
/// progress.csv, the learning curve of a training run: a header, then one row per
/// iteration with the fields of trpo_ros/TrainingStats (TrainingStats.msg documents
/// each) and wall_seconds, the wall time since training started (summed over resumed
/// runs). Numbers are written with 17 significant digits (exact doubles); a mean_return
/// of an iteration without a completed episode is "nan".

#include <string>

#include "trpo_ros/core/trainer.h"

namespace trpo_ros {

/// The column names, comma separated, without a newline: iteration, policy_version,
/// env_steps, episodes, wall_seconds, mean_return, kl, max_kl, entropy,
/// surrogate_before, surrogate_after, surrogate_improvement, expected_improvement,
/// cg_iterations, cg_residual, line_search_steps, step_accepted (0/1), value_loss,
/// sampling_seconds, update_seconds.
const std::string& progressHeader();

/// The row of iteration `result`, without a newline. wall_seconds and sampling_seconds
/// in s.
std::string progressRow(const IterationResult& result, double wall_seconds,
                        double sampling_seconds);

/// The shortest text that reads back as the same double (std::to_chars): 0.1, not
/// 0.10000000000000001; nan, inf and -inf as such.
std::string exactNumber(double value);

}  // namespace trpo_ros
