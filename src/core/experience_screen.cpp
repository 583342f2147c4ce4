#include "trpo_ros/core/experience_screen.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace trpo_ros {
namespace {

[[noreturn]] void reject(const std::string& field, Eigen::Index row, Eigen::Index col,
                         double value, const std::string& bound) {
  std::ostringstream s;
  s.precision(6);
  s << field << "[" << row;
  if (col >= 0) s << ", " << col;
  s << "] = " << value << " is beyond what the task can produce (" << bound << ")";
  throw std::invalid_argument(s.str());
}

void checkObservations(const char* field, const Eigen::MatrixXd& observations,
                       const Eigen::VectorXd& bound) {
  if (observations.size() == 0) return;
  for (Eigen::Index c = 0; c < observations.cols(); ++c) {
    for (Eigen::Index r = 0; r < observations.rows(); ++r) {
      if (!(std::abs(observations(r, c)) <= bound(r))) {
        std::ostringstream b;
        b << "|observation " << r << "| <= " << bound(r);
        reject(field, r, c, observations(r, c), b.str());
      }
    }
  }
}

void checkMagnitudes(const char* field, const Eigen::Ref<const Eigen::VectorXd>& values,
                     double bound, const char* what) {
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (!(std::abs(values(i)) <= bound)) {
      std::ostringstream b;
      b << what << " <= " << bound;
      reject(field, i, -1, values(i), b.str());
    }
  }
}

void checkBehaviour(const char* field, const Eigen::MatrixXd& observations,
                    const Eigen::MatrixXd& stored, const StochasticPolicy& policy,
                    double tolerance) {
  if (stored.cols() == 0) return;
  Eigen::MatrixXd normalized, expected;
  policy.normalizer().normalizeBatch(observations, &normalized);
  // The policy over chunks of columns: a whole batch's activations are megabytes of fresh
  // pages per batch, on the learner's path from the last batch to the update.
  constexpr Eigen::Index kChunk = 128;
  PolicyWorkspace workspace;
  for (Eigen::Index start = 0; start < stored.cols(); start += kChunk) {
    const Eigen::Index columns = std::min(kChunk, stored.cols() - start);
    policy.distributions(policy.theta(), normalized.middleCols(start, columns), &workspace,
                         &expected);
    for (Eigen::Index j = 0; j < columns; ++j) {
      const Eigen::Index c = start + j;
      for (Eigen::Index r = 0; r < stored.rows(); ++r) {
        if (!(std::abs(stored(r, c) - expected(r, j)) <=
              tolerance * (1.0 + std::abs(expected(r, j))))) {
          std::ostringstream s;
          s << field << "[" << r << ", " << c << "] = " << stored(r, c)
            << " is not the distribution of the policy version the batch claims ("
            << expected(r, j) << " at that observation)";
          throw std::invalid_argument(s.str());
        }
      }
    }
  }
}

/// `actions` (A x N*k) against the distributions (D x N), k actions per distribution.
void checkActions(const char* field, const Eigen::MatrixXd& actions,
                  const Eigen::MatrixXd& distributions, int k, const StochasticPolicy& policy,
                  double sigmas) {
  if (actions.cols() == 0) return;
  if (policy.isDiscrete()) {
    const int count = policy.architecture().action_size;
    for (Eigen::Index c = 0; c < actions.cols(); ++c) {
      const double a = actions(0, c);
      if (!(a >= 0.0 && a < count && a == std::floor(a))) {
        reject(field, 0, c, a, "an action index in [0, " + std::to_string(count) + ")");
      }
    }
    return;
  }
  // Gaussian parameters: the means, then the log standard deviations (distribution.h).
  const Eigen::Index a_size = actions.rows();
  for (Eigen::Index c = 0; c < actions.cols(); ++c) {
    const Eigen::Index d = c / k;
    for (Eigen::Index j = 0; j < a_size; ++j) {
      const double mean = distributions(j, d);
      const double std = std::exp(distributions(a_size + j, d));
      if (!(std::abs(actions(j, c) - mean) <= sigmas * std)) {
        std::ostringstream b;
        b << "|action - mean| <= " << sigmas << " std = " << sigmas * std << " around mean " << mean;
        reject(field, j, c, actions(j, c), b.str());
      }
    }
  }
}

}  // namespace

void screenExperience(const ExperienceBatch& batch, const StochasticPolicy& policy,
                      const ExperienceBounds& bounds) {
  if (bounds.observation.size() != policy.observationSize()) {
    throw std::invalid_argument("screenExperience: " + std::to_string(bounds.observation.size()) +
                                " observation bounds for a policy of " +
                                std::to_string(policy.observationSize()) + " observations");
  }
  const PathBatch& p = batch.paths;
  checkObservations("paths.observations", p.observations, bounds.observation);
  checkObservations("paths.final_observations", p.final_observations, bounds.observation);
  checkMagnitudes("paths.rewards", p.rewards, bounds.reward, "|reward| per step");
  checkMagnitudes("paths.episode_returns",
                  Eigen::Map<const Eigen::VectorXd>(p.episode_returns.data(),
                                                    static_cast<Eigen::Index>(p.episode_returns.size())),
                  bounds.episode_return, "|episode return|");
  if (p.numSteps() > 0) {
    checkBehaviour("paths.distributions", p.observations, p.distributions, policy,
                   bounds.distribution_tolerance);
    checkActions("paths.actions", p.actions, p.distributions, 1, policy, bounds.action_sigmas);
  }
  const VineBatch& v = batch.vine;
  if (v.numStates() > 0) {
    checkObservations("vine.observations", v.observations, bounds.observation);
    checkMagnitudes("vine.q", v.q, bounds.q, "|Q|");
    checkBehaviour("vine.distributions", v.observations, v.distributions, policy,
                   bounds.distribution_tolerance);
    checkActions("vine.actions", v.actions, v.distributions, v.actions_per_state, policy,
                 bounds.action_sigmas);
  }
}

}  // namespace trpo_ros
