#include "trpo_ros/core/estimators.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace trpo_ros {
namespace {

void checkUnitInterval(double x, const char* name) {
  if (!(x >= 0.0 && x <= 1.0)) {
    throw std::invalid_argument(std::string(name) + " must be in [0, 1], got " +
                                std::to_string(x));
  }
}

void checkSize(Eigen::Index actual, Eigen::Index expected, const char* what) {
  if (actual != expected) {
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(actual) +
                                " entries, expected " + std::to_string(expected));
  }
}

/// The one backward recursion behind both estimators, per segment [b, e):
///   out_t = r_t + gamma v_{t+1} - v_t + gamma lambda out_{t+1},  out_e = 0,
/// with v_{e} the bootstrap (0 after termination). values == nullptr means v = 0 inside
/// the segment, which with lambda = 1 is the discounted return to go.
void backwardRecursion(const PathBatch& paths, double gamma, double lambda,
                       const Eigen::Ref<const Eigen::VectorXd>* values,
                       const Eigen::Ref<const Eigen::VectorXd>& final_values,
                       Eigen::VectorXd* out) {
  checkSegments(paths);
  checkUnitInterval(gamma, "gamma");
  checkUnitInterval(lambda, "lambda");
  const int n = paths.numSteps();
  const int segments = static_cast<int>(paths.segment_ends.size());
  if (values) checkSize((*values).size(), n, "values");
  checkSize(final_values.size(), segments, "final_values");
  out->resize(n);
  int begin = 0;
  for (int s = 0; s < segments; ++s) {
    const int end = paths.segment_ends[s];
    double next_value = paths.segment_terminal[s] ? 0.0 : final_values(s);
    double accumulated = 0.0;
    for (int t = end - 1; t >= begin; --t) {
      const double value = values ? (*values)(t) : 0.0;
      const double delta = paths.rewards(t) + gamma * next_value - value;
      accumulated = delta + gamma * lambda * accumulated;
      (*out)(t) = accumulated;
      next_value = value;
    }
    begin = end;
  }
}

}  // namespace

void checkSegments(const PathBatch& paths) {
  const int n = paths.numSteps();
  if (paths.observations.cols() != n || paths.actions.cols() != n) {
    throw std::invalid_argument(
        "PathBatch: " + std::to_string(n) + " rewards but " +
        std::to_string(paths.observations.cols()) + " observation and " +
        std::to_string(paths.actions.cols()) + " action columns");
  }
  const std::size_t segments = paths.segment_ends.size();
  if (paths.segment_terminal.size() != segments) {
    throw std::invalid_argument("PathBatch: " + std::to_string(segments) +
                                " segment_ends but " +
                                std::to_string(paths.segment_terminal.size()) +
                                " segment_terminal flags");
  }
  if (static_cast<std::size_t>(paths.final_observations.cols()) != segments) {
    throw std::invalid_argument("PathBatch: " + std::to_string(segments) +
                                " segments but " +
                                std::to_string(paths.final_observations.cols()) +
                                " final_observations columns");
  }
  if (n > 0 && paths.final_observations.rows() != paths.observations.rows()) {
    throw std::invalid_argument("PathBatch: final_observations have " +
                                std::to_string(paths.final_observations.rows()) +
                                " rows, observations " +
                                std::to_string(paths.observations.rows()));
  }
  int previous = 0;
  for (std::size_t s = 0; s < segments; ++s) {
    if (paths.segment_ends[s] <= previous) {
      throw std::invalid_argument("PathBatch: segment_ends must be strictly increasing "
                                  "and positive; segment " + std::to_string(s) +
                                  " ends at " + std::to_string(paths.segment_ends[s]));
    }
    previous = paths.segment_ends[s];
  }
  if (previous != n) {
    throw std::invalid_argument("PathBatch: the last segment ends at " +
                                std::to_string(previous) + " but there are " +
                                std::to_string(n) + " steps");
  }
}

void discountedReturns(const PathBatch& paths, double gamma,
                       const Eigen::Ref<const Eigen::VectorXd>& final_values,
                       Eigen::VectorXd* returns) {
  backwardRecursion(paths, gamma, 1.0, nullptr, final_values, returns);
}

void generalizedAdvantages(const PathBatch& paths, double gamma, double lambda,
                           const Eigen::Ref<const Eigen::VectorXd>& values,
                           const Eigen::Ref<const Eigen::VectorXd>& final_values,
                           Eigen::VectorXd* advantages, Eigen::VectorXd* lambda_returns) {
  backwardRecursion(paths, gamma, lambda, &values, final_values, advantages);
  if (lambda_returns) *lambda_returns = *advantages + values;
}

void standardize(Eigen::VectorXd* values) {
  if (values->size() == 0) throw std::invalid_argument("standardize: empty vector");
  if (!values->allFinite()) {
    throw std::invalid_argument("standardize: vector holds a non-finite number");
  }
  const double mean = values->mean();
  const double std_dev =
      std::sqrt((values->array() - mean).square().sum() / static_cast<double>(values->size()));
  values->array() = (values->array() - mean) / (std_dev + 1e-8);
}

}  // namespace trpo_ros
