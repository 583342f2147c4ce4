#include "trpo_ros/core/fisher.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

namespace trpo_ros {

std::vector<int> subsampleIndices(int n, double fraction, std::uint64_t seed) {
  if (n < 1) throw std::invalid_argument("subsampleIndices: no states to subsample");
  if (!(fraction > 0.0 && fraction <= 1.0)) {
    throw std::invalid_argument("subsampleIndices: fraction must be in (0, 1], got " +
                                std::to_string(fraction));
  }
  std::vector<int> indices(n);
  std::iota(indices.begin(), indices.end(), 0);
  const int m = std::clamp(static_cast<int>(std::lround(fraction * n)), 1, n);
  if (m == n) return indices;
  // Partial Fisher-Yates on the engine's raw output: the same choice with any standard library.
  std::mt19937_64 engine(seed);
  for (int i = 0; i < m; ++i) {
    const int j = i + static_cast<int>(engine() % static_cast<std::uint64_t>(n - i));
    std::swap(indices[i], indices[j]);
  }
  indices.resize(m);
  std::sort(indices.begin(), indices.end());
  return indices;
}

template <typename Scalar>
BasicFisherVectorProduct<Scalar>::BasicFisherVectorProduct(
    const StochasticPolicy& policy, const Eigen::Ref<const Eigen::VectorXd>& theta_old,
    const TrpoBatch& batch, const FisherSettings& settings, BasicPolicyWorkspace<Scalar>* workspace)
    : policy_(policy),
      settings_(settings),
      theta_old_(theta_old.cast<Scalar>()),
      states_(subsampleIndices(batch.numStates(), settings.subsample, settings.seed)),
      actions_per_state_(batch.actions_per_state),
      workspace_(workspace != nullptr ? workspace : &own_workspace_) {
  if (!(settings.damping >= 0.0)) {
    throw std::invalid_argument("FisherVectorProduct: damping must be >= 0, got " +
                                std::to_string(settings.damping));
  }
  if (batch.observations.rows() != policy.observationSize()) {
    throw std::invalid_argument(
        "FisherVectorProduct: observations have " + std::to_string(batch.observations.rows()) +
        " rows, the policy takes " + std::to_string(policy.observationSize()));
  }
  const int m = static_cast<int>(states_.size());
  Matrix observations(batch.observations.rows(), m);
  for (int i = 0; i < m; ++i) {
    observations.col(i) = batch.observations.col(states_[i]).template cast<Scalar>();
  }
  policy.distributions(theta_old_, observations, workspace_, &old_params_);

  if (settings.kind == FisherKind::kEmpirical) {
    const int k = actions_per_state_;
    if (batch.actions.rows() != policy.actionSize() ||
        batch.actions.cols() != static_cast<Eigen::Index>(batch.numStates()) * k) {
      throw std::invalid_argument("FisherVectorProduct: the empirical Fisher needs " +
                                  std::to_string(policy.actionSize()) + "x" +
                                  std::to_string(batch.numStates() * k) + " actions");
    }
    // Scores in double (the distribution's API), then stored in Scalar.
    Eigen::MatrixXd params(old_params_.rows(), m * k);
    Eigen::MatrixXd actions(batch.actions.rows(), m * k);
    for (int i = 0; i < m; ++i) {
      params.middleCols(i * k, k) = old_params_.col(i).template cast<double>().replicate(1, k);
      actions.middleCols(i * k, k) = batch.actions.middleCols(states_[i] * k, k);
    }
    Eigen::MatrixXd scores;
    policy.distribution().logProbGradient(params, actions, &scores);
    scores_ = scores.cast<Scalar>();
  }
  tangent_.resize(theta_old_.size());
  product_.resize(theta_old_.size());
  param_tangents_.resize(old_params_.rows(), m);
  metric_tangents_.resize(old_params_.rows(), m);
}

template <typename Scalar>
void BasicFisherVectorProduct<Scalar>::apply(const Eigen::Ref<const Eigen::VectorXd>& v,
                                             Eigen::VectorXd* out) {
  const double m = static_cast<double>(states_.size());
  // A is linear: the product runs on v / max|v_i| and is scaled back, so the float
  // range (~1e38) never limits the magnitude of v.
  const double largest = v.cwiseAbs().maxCoeff();
  const double scale = largest > 0.0 ? largest : 1.0;
  tangent_ = (v / scale).cast<Scalar>();
  policy_.distributionJvp(theta_old_, tangent_, workspace_, &param_tangents_);  // J v
  if (settings_.kind == FisherKind::kAnalytic) {
    policy_.distribution().fisherProduct(old_params_, param_tangents_, &metric_tangents_);
  } else {
    // (1/K) sum_k g_k (g_k . u), one dot product per column: no temporaries.
    const int k = actions_per_state_;
    metric_tangents_.setZero();
    for (Eigen::Index i = 0; i < param_tangents_.cols(); ++i) {
      for (int j = 0; j < k; ++j) {
        const auto g = scores_.col(i * k + j);
        metric_tangents_.col(i) += (g.dot(param_tangents_.col(i)) / Scalar(k)) * g;
      }
    }
  }
  policy_.distributionVjp(theta_old_, metric_tangents_, workspace_, &product_);  // J^T M J v
  if (out->size() != v.size()) out->resize(v.size());
  *out = product_.template cast<double>() * (scale / m);
  out->noalias() += settings_.damping * v;  // damping: A + damping I
}

template <typename Scalar>
LinearOperator BasicFisherVectorProduct<Scalar>::asOperator() {
  return
      [this](const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd* out) { apply(v, out); };
}

template class BasicFisherVectorProduct<double>;
template class BasicFisherVectorProduct<float>;

}  // namespace trpo_ros
