#pragma once
/// @file surrogate.h
/// The sample estimates of the surrogate objective L_theta_old(theta) (paper section 5)
/// and the batch the TRPO update consumes.

#include <Eigen/Core>

#include "trpo_ros/core/distribution.h"

namespace trpo_ros {

/// Which estimator of the surrogate the batch feeds (paper section 5).
enum class SurrogateKind {
  /// Eq. 14 with q = pi_old (single path, 5.1): L = (1/N) sum_n r_n A_n,
  /// r_n = pi(a_n|s_n) / pi_old(a_n|s_n). K = 1.
  kSinglePath,
  /// Eq. 15 (vine, small discrete action space, one branch per action):
  /// L = (1/S) sum_s sum_k pi(a_k|s) Q_{s,k}. Needs a categorical policy and, at every
  /// state, each of the K = number-of-actions actions exactly once.
  kVineAllActions,
  /// Eq. 16 (vine, self-normalised importance sampling over the K branch actions):
  /// L = (1/S) sum_s [sum_k w_{s,k} Q_{s,k}] / [sum_k w_{s,k}], w = pi / pi_old.
  kVineSelfNormalized,
};

/// Everything one TRPO update reads. S states, K actions per state, samples state-major:
/// sample j belongs to state j / K.
struct TrpoBatch {
  SurrogateKind surrogate = SurrogateKind::kSinglePath;
  int actions_per_state = 1;          ///< K (1 for single path)
  Eigen::MatrixXd observations;       ///< normalised observations, observation_size x S
  Eigen::MatrixXd old_distributions;  ///< pi_old's parameters at each state, D x S
  Eigen::MatrixXd actions;            ///< action_size x (S K)
  /// Per sample: the advantage estimate A (single path) or the branch return Q (vine).
  Eigen::VectorXd advantages;

  int numStates() const { return static_cast<int>(observations.cols()); }
  int numSamples() const { return static_cast<int>(advantages.size()); }
};

/// The surrogate as a function of the new distribution parameters at the S states.
/// Behaviour log-probabilities log pi_old(a_j|s_j) are computed once, at construction.
/// Keeps references to `distribution` and `batch`: both must outlive it.
class Surrogate {
 public:
  /// Validates the batch against the distribution: shapes, K (1 for single path), finite
  /// advantages and old parameters, and for kVineAllActions a categorical distribution
  /// with each action listed once per state. @throws std::invalid_argument.
  Surrogate(const Distribution& distribution, const TrpoBatch& batch);

  /// L at new parameters `params` (D x S).
  double value(const Eigen::Ref<const Eigen::MatrixXd>& params) const;
  /// L and dL/dparams (D x S, resized).
  double valueAndGradient(const Eigen::Ref<const Eigen::MatrixXd>& params,
                          Eigen::MatrixXd* gradient) const;

  const Eigen::VectorXd& oldLogProbs() const { return old_log_probs_; }

 private:
  /// Per-sample log pi(a_j | params of state j / K) and, if `weights` is given, the
  /// per-sample coefficient c_j of dL/dlog pi_j; returns L.
  double evaluate(const Eigen::Ref<const Eigen::MatrixXd>& params, Eigen::VectorXd* weights) const;
  /// params (D x S) repeated K times per state (D x S K): a view of `params` when K = 1,
  /// else written into `storage`.
  Eigen::Ref<const Eigen::MatrixXd> perSample(const Eigen::Ref<const Eigen::MatrixXd>& params,
                                              Eigen::MatrixXd* storage) const;

  const Distribution& distribution_;
  const TrpoBatch& batch_;
  Eigen::VectorXd old_log_probs_;
};

}  // namespace trpo_ros
