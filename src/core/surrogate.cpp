#include "trpo_ros/core/surrogate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace trpo_ros {

namespace {

void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("Surrogate: " + message);
}

}  // namespace

Surrogate::Surrogate(const Distribution& distribution, const TrpoBatch& batch)
    : distribution_(distribution), batch_(batch) {
  const int k = batch.actions_per_state;
  const int states = batch.numStates();
  require(k >= 1, "actions_per_state must be >= 1, got " + std::to_string(k));
  require(states >= 1, "the batch has no states");
  require(batch.surrogate != SurrogateKind::kSinglePath || k == 1,
          "single path needs actions_per_state 1, got " + std::to_string(k));
  require(batch.old_distributions.rows() == distribution.paramSize() &&
              batch.old_distributions.cols() == states,
          "old_distributions is " + std::to_string(batch.old_distributions.rows()) + "x" +
              std::to_string(batch.old_distributions.cols()) + ", expected " +
              std::to_string(distribution.paramSize()) + "x" + std::to_string(states));
  require(batch.actions.rows() == distribution.actionSize() &&
              batch.actions.cols() == static_cast<Eigen::Index>(states) * k,
          "actions is " + std::to_string(batch.actions.rows()) + "x" +
              std::to_string(batch.actions.cols()) + ", expected " +
              std::to_string(distribution.actionSize()) + "x" + std::to_string(states * k));
  require(batch.advantages.size() == static_cast<Eigen::Index>(states) * k,
          "advantages has " + std::to_string(batch.advantages.size()) + " entries, expected " +
              std::to_string(states * k));
  require(batch.advantages.allFinite() && batch.old_distributions.allFinite() &&
              batch.actions.allFinite(),
          "the batch has a non-finite advantage, action or old parameter");
  if (batch.surrogate == SurrogateKind::kVineAllActions) {
    const auto* categorical = dynamic_cast<const Categorical*>(&distribution);
    require(categorical != nullptr && k == distribution.paramSize(),
            "eq. 15 needs a categorical policy with one branch per action (K = " +
                std::to_string(distribution.paramSize()) + "), got K = " + std::to_string(k));
    std::vector<int> seen(k);
    for (int s = 0; s < states; ++s) {
      std::fill(seen.begin(), seen.end(), 0);
      for (int j = 0; j < k; ++j) {
        const int a = categorical->actionIndex(batch.actions(0, s * k + j));
        require(++seen[a] == 1, "eq. 15: state " + std::to_string(s) + " lists action " +
                                    std::to_string(a) + " twice");
      }
    }
  }
  Eigen::MatrixXd storage;
  distribution.logProb(perSample(batch.old_distributions, &storage), batch.actions,
                       &old_log_probs_);
}

Eigen::Ref<const Eigen::MatrixXd> Surrogate::perSample(
    const Eigen::Ref<const Eigen::MatrixXd>& params, Eigen::MatrixXd* storage) const {
  const int k = batch_.actions_per_state;
  if (k == 1) return params;
  storage->resize(params.rows(), params.cols() * k);
  for (Eigen::Index s = 0; s < params.cols(); ++s) {
    storage->middleCols(s * k, k) = params.col(s).replicate(1, k);
  }
  return *storage;
}

double Surrogate::evaluate(const Eigen::Ref<const Eigen::MatrixXd>& params,
                           Eigen::VectorXd* coefficients) const {
  const int k = batch_.actions_per_state;
  const int states = batch_.numStates();
  if (params.rows() != distribution_.paramSize() || params.cols() != states) {
    throw std::invalid_argument("Surrogate: parameters are " + std::to_string(params.rows()) + "x" +
                                std::to_string(params.cols()) + ", expected " +
                                std::to_string(distribution_.paramSize()) + "x" +
                                std::to_string(states));
  }
  Eigen::MatrixXd storage;
  Eigen::VectorXd log_probs;
  distribution_.logProb(perSample(params, &storage), batch_.actions, &log_probs);
  const Eigen::VectorXd& q = batch_.advantages;
  const int samples = batch_.numSamples();
  if (coefficients != nullptr) coefficients->resize(samples);

  switch (batch_.surrogate) {
    case SurrogateKind::kSinglePath: {
      // Eq. 14: the ratio's derivative in log pi is the ratio itself.
      const Eigen::ArrayXd ratio = (log_probs - old_log_probs_).array().exp();
      if (coefficients != nullptr) coefficients->array() = ratio * q.array() / samples;
      return (ratio * q.array()).sum() / samples;
    }
    case SurrogateKind::kVineAllActions: {
      // Eq. 15: pi itself, not a ratio; d pi / d log pi = pi.
      const Eigen::ArrayXd pi = log_probs.array().exp();
      if (coefficients != nullptr) coefficients->array() = pi * q.array() / states;
      return (pi * q.array()).sum() / states;
    }
    case SurrogateKind::kVineSelfNormalized: {
      // Eq. 16 per state: L_s = sum_k w_k Q_k / W, W = sum_k w_k, so
      // dL_s / dlog w_k = w_k (Q_k - L_s) / W. Shifting log w by its max leaves L_s as is.
      double total = 0.0;
      for (int s = 0; s < states; ++s) {
        const Eigen::ArrayXd log_w = (log_probs - old_log_probs_).segment(s * k, k).array();
        const Eigen::ArrayXd w = (log_w - log_w.maxCoeff()).exp();
        const Eigen::ArrayXd q_s = q.segment(s * k, k).array();
        const double weight_sum = w.sum();
        const double l_s = (w * q_s).sum() / weight_sum;
        if (coefficients != nullptr) {
          coefficients->segment(s * k, k).array() = w * (q_s - l_s) / (weight_sum * states);
        }
        total += l_s;
      }
      return total / states;
    }
  }
  throw std::invalid_argument("Surrogate: unknown surrogate kind");
}

double Surrogate::value(const Eigen::Ref<const Eigen::MatrixXd>& params) const {
  return evaluate(params, nullptr);
}

double Surrogate::valueAndGradient(const Eigen::Ref<const Eigen::MatrixXd>& params,
                                   Eigen::MatrixXd* gradient) const {
  Eigen::VectorXd coefficients;
  const double value = evaluate(params, &coefficients);
  const int k = batch_.actions_per_state;
  if (k == 1) {  // one sample per state: written in place
    distribution_.logProbGradient(params, batch_.actions, gradient);
    gradient->array().rowwise() *= coefficients.transpose().array();
    return value;
  }
  Eigen::MatrixXd storage;
  Eigen::MatrixXd per_sample;
  distribution_.logProbGradient(perSample(params, &storage), batch_.actions, &per_sample);
  per_sample.array().rowwise() *= coefficients.transpose().array();
  gradient->resize(params.rows(), params.cols());
  for (Eigen::Index s = 0; s < params.cols(); ++s) {
    gradient->col(s) = per_sample.middleCols(s * k, k).rowwise().sum();
  }
  return value;
}

}  // namespace trpo_ros
