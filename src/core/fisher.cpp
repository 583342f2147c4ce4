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
    const TrpoBatch& batch, const FisherSettings& settings, BasicPolicyWorkspace<Scalar>* workspace,
    BlockThreads* threads, std::vector<BasicPolicyWorkspace<Scalar>>* block_workspaces)
    : policy_(policy),
      settings_(settings),
      theta_old_(theta_old.cast<Scalar>()),
      states_(subsampleIndices(batch.numStates(), settings.subsample, settings.seed)),
      actions_per_state_(batch.actions_per_state) {
  if (!(settings.damping >= 0.0)) {
    throw std::invalid_argument("FisherVectorProduct: damping must be >= 0, got " +
                                std::to_string(settings.damping));
  }
  if (settings.blocks < 1) {
    throw std::invalid_argument("FisherVectorProduct: blocks must be >= 1, got " +
                                std::to_string(settings.blocks));
  }
  if (batch.observations.rows() != policy.observationSize()) {
    throw std::invalid_argument(
        "FisherVectorProduct: observations have " + std::to_string(batch.observations.rows()) +
        " rows, the policy takes " + std::to_string(policy.observationSize()));
  }
  if (settings.kind == FisherKind::kEmpirical &&
      (batch.actions.rows() != policy.actionSize() ||
       batch.actions.cols() != static_cast<Eigen::Index>(batch.numStates()) * actions_per_state_)) {
    throw std::invalid_argument("FisherVectorProduct: the empirical Fisher needs " +
                                std::to_string(policy.actionSize()) + "x" +
                                std::to_string(batch.numStates() * actions_per_state_) +
                                " actions");
  }
  // Contiguous blocks of near-equal size (no empty one), in state order.
  const int m = static_cast<int>(states_.size());
  const int count = std::min(settings.blocks, m);
  blocks_.resize(static_cast<std::size_t>(count));
  if (block_workspaces != nullptr && count > 1) block_workspaces->resize(count - 1);
  for (int b = 0; b < count; ++b) {
    Block& block = blocks_[static_cast<std::size_t>(b)];
    block.first = static_cast<int>(static_cast<long long>(m) * b / count);
    block.count = static_cast<int>(static_cast<long long>(m) * (b + 1) / count) - block.first;
    block.workspace = b == 0 && workspace != nullptr ? workspace : &block.own_workspace;
    if (b > 0 && block_workspaces != nullptr) block.workspace = &(*block_workspaces)[b - 1];
  }
  if (count > 1) {
    if (threads != nullptr && threads->blocks() == count) {
      run_threads_ = threads;
    } else {
      threads_ = std::make_unique<BlockThreads>(count);
      run_threads_ = threads_.get();
    }
    run_threads_->run([&](int b) { prepare(batch, &blocks_[static_cast<std::size_t>(b)]); });
  } else {
    prepare(batch, &blocks_[0]);
  }
  tangent_.resize(theta_old_.size());
  if (count > 1) product_.resize(theta_old_.size());
}

// The block's forward pass at theta_old (and its scores for the empirical FIM).
template <typename Scalar>
void BasicFisherVectorProduct<Scalar>::prepare(const TrpoBatch& batch, Block* block) const {
  Matrix observations(batch.observations.rows(), block->count);
  for (int i = 0; i < block->count; ++i) {
    observations.col(i) = batch.observations.col(states_[block->first + i]).template cast<Scalar>();
  }
  policy_.distributions(theta_old_, observations, block->workspace, &block->old_params);
  if (settings_.kind == FisherKind::kEmpirical) {
    const int k = actions_per_state_;
    // Scores in double (the distribution's API), then stored in Scalar.
    Eigen::MatrixXd params(block->old_params.rows(), block->count * k);
    Eigen::MatrixXd actions(batch.actions.rows(), block->count * k);
    for (int i = 0; i < block->count; ++i) {
      params.middleCols(i * k, k) =
          block->old_params.col(i).template cast<double>().replicate(1, k);
      actions.middleCols(i * k, k) = batch.actions.middleCols(states_[block->first + i] * k, k);
    }
    Eigen::MatrixXd scores;
    policy_.distribution().logProbGradient(params, actions, &scores);
    block->scores = scores.cast<Scalar>();
  }
  block->param_tangents.resize(block->old_params.rows(), block->count);
  block->metric_tangents.resize(block->old_params.rows(), block->count);
  block->product.resize(theta_old_.size());
}

// block->product = sum over the block's states of J_n^T M_n J_n tangent_.
template <typename Scalar>
void BasicFisherVectorProduct<Scalar>::multiply(Block* block) const {
  policy_.distributionJvp(theta_old_, tangent_, block->workspace, &block->param_tangents);  // J v
  if (settings_.kind == FisherKind::kAnalytic) {
    policy_.distribution().fisherProduct(block->old_params, block->param_tangents,
                                         &block->metric_tangents);
  } else {
    // (1/K) sum_k g_k (g_k . u), one dot product per column: no temporaries.
    const int k = actions_per_state_;
    block->metric_tangents.setZero();
    for (Eigen::Index i = 0; i < block->param_tangents.cols(); ++i) {
      for (int j = 0; j < k; ++j) {
        const auto g = block->scores.col(i * k + j);
        block->metric_tangents.col(i) += (g.dot(block->param_tangents.col(i)) / Scalar(k)) * g;
      }
    }
  }
  policy_.distributionVjp(theta_old_, block->metric_tangents, block->workspace,
                          &block->product);  // J^T M J v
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
  const Vector* product = &blocks_[0].product;
  if (run_threads_ != nullptr) {
    run_threads_->run([this](int b) { multiply(&blocks_[static_cast<std::size_t>(b)]); });
    product_ = blocks_[0].product;
    for (std::size_t b = 1; b < blocks_.size(); ++b) product_ += blocks_[b].product;
    product = &product_;
  } else {
    multiply(&blocks_[0]);
  }
  if (out->size() != v.size()) out->resize(v.size());
  *out = product->template cast<double>() * (scale / m);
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
