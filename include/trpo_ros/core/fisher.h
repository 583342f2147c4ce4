#pragma once
/// @file fisher.h
/// Fisher-vector product of the policy at theta_old (paper, appendix C.1):
///   A v = (1/m) sum_{n in subsample} J_n^T M_n J_n v  +  damping v,
/// J_n = d(distribution parameters at state n) / d theta, m subsampled states.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/core/block_threads.h"
#include "trpo_ros/core/conjugate_gradient.h"
#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/surrogate.h"

namespace trpo_ros {

/// Which matrix M_n the product uses.
enum class FisherKind {
  /// M_n = M(p_n), the analytic Fisher matrix of the distribution, i.e. the Hessian of
  /// KL(pi_old || pi) in the parameters: A is the Hessian of the mean KL at theta_old
  /// (the paper's choice, section 6).
  kAnalytic,
  /// M_n = (1/K) sum_k g_{n,k} g_{n,k}^T with g = d log pi_old(a_{n,k} | s_n) / dp: A is
  /// the empirical FIM (1/N) sum_j grad log pi_j grad log pi_j^T over the sampled
  /// actions, the "covariance matrix of the gradients" of section 6 (uncentred: the
  /// score has mean zero), computed without storing the per-sample gradients.
  kEmpirical,
};

struct FisherSettings {
  FisherKind kind = FisherKind::kAnalytic;
  double subsample = 0.1;  ///< fraction of the batch's states used, in (0, 1] (paper: 10%)
  double damping = 0.1;    ///< added as damping * v (references: 0.1)
  std::uint64_t seed = 0;  ///< picks the subsample; the same seed picks the same states
  /// The subsampled states split into this many contiguous blocks, each product on its
  /// own thread, the blocks' sums added in block order: the result depends on `blocks`
  /// (float rounding), never on timing. 1 is one pass on the calling thread.
  int blocks = 1;
};

/// The product above, set up once per update: the states are subsampled and the network
/// is run forward at theta_old at construction; apply() reuses that pass and allocates
/// nothing, so a CG loop over it allocates nothing. With settings.blocks > 1 the states
/// are split over that many threads, started at construction and kept for its life.
///
/// Scalar is the precision of the products J v, M u, J^T w: double, or float for about
/// half the time (`./trpo bench update` prints both; most reference implementations run
/// entirely in float32). v and A v stay double; the 1/m average and the damping are
/// applied in double.
template <typename Scalar>
class BasicFisherVectorProduct {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  /// `workspace` (optional) holds the forward pass (of the first block) instead of an
  /// internal one, so that memory sized by an earlier update is reused (it must outlive
  /// this object).
  /// @throws std::invalid_argument on shape mismatch, subsample outside (0, 1],
  /// negative damping, or blocks < 1.
  /// `threads` (optional, blocks() equal to the block count) runs the blocks instead of
  /// threads started here, and `block_workspaces` (optional, resized) holds the forward
  /// passes of blocks 1.., both kept by the caller from one update to the next.
  BasicFisherVectorProduct(const StochasticPolicy& policy,
                           const Eigen::Ref<const Eigen::VectorXd>& theta_old,
                           const TrpoBatch& batch, const FisherSettings& settings,
                           BasicPolicyWorkspace<Scalar>* workspace = nullptr,
                           BlockThreads* threads = nullptr,
                           std::vector<BasicPolicyWorkspace<Scalar>>* block_workspaces = nullptr);
  // asOperator() captures this, and workspace_ may point into this object.
  BasicFisherVectorProduct(const BasicFisherVectorProduct&) = delete;
  BasicFisherVectorProduct& operator=(const BasicFisherVectorProduct&) = delete;

  /// out = A v (numParameters(), resized once). Not thread-safe (internal scratch).
  void apply(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd* out);
  /// apply() as a LinearOperator for conjugateGradient(); valid while *this lives.
  LinearOperator asOperator();

  /// Indices (into the batch's states) of the m subsampled states, ascending.
  const std::vector<int>& states() const { return states_; }

 private:
  /// One contiguous block of the subsampled states, m_b of them.
  struct Block {
    int first = 0;  ///< its first state's position in states_
    int count = 0;  ///< m_b
    BasicPolicyWorkspace<Scalar> own_workspace;
    BasicPolicyWorkspace<Scalar>* workspace = nullptr;  ///< forward pass at theta_old
    Matrix old_params;       ///< D x m_b
    Matrix scores;           ///< kEmpirical: D x (m_b K), grad log pi_old per sample
    Matrix param_tangents;   ///< J v, D x m_b
    Matrix metric_tangents;  ///< M J v, D x m_b
    Vector product;          ///< J^T M J v summed over the block
  };
  void prepare(const TrpoBatch& batch, Block* block) const;
  void multiply(Block* block) const;

  const StochasticPolicy& policy_;
  FisherSettings settings_;
  Vector theta_old_;
  std::vector<int> states_;
  int actions_per_state_;
  std::vector<Block> blocks_;
  std::unique_ptr<BlockThreads> threads_;  ///< blocks_.size() > 1 without the caller's
  BlockThreads* run_threads_ = nullptr;    ///< threads_ or the caller's (blocks_.size() > 1)
  Vector tangent_;                         ///< v in Scalar
  Vector product_;                         ///< J^T M J v summed over the blocks (> 1)
};

using FisherVectorProduct = BasicFisherVectorProduct<double>;
using FisherVectorProductF = BasicFisherVectorProduct<float>;

/// Indices of round(fraction * n) of 0..n-1 (at least 1), ascending, chosen uniformly
/// without replacement from `seed`; all of them when fraction >= 1.
/// @throws std::invalid_argument if n < 1 or fraction is not in (0, 1].
std::vector<int> subsampleIndices(int n, double fraction, std::uint64_t seed);

}  // namespace trpo_ros
