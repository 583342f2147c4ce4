#include "trpo_ros/core/policy.h"

#include <stdexcept>
#include <string>

namespace trpo_ros {

namespace {

MlpLayout networkLayout(const PolicyArchitecture& architecture) {
  if (architecture.observation_size < 1) {
    throw std::invalid_argument("StochasticPolicy: observation_size must be positive, got " +
                                std::to_string(architecture.observation_size));
  }
  if (architecture.action_size < 1) {
    throw std::invalid_argument("StochasticPolicy: action_size must be positive, got " +
                                std::to_string(architecture.action_size));
  }
  // The network outputs the mean (Gaussian) or the logits (categorical): action_size rows.
  return MlpLayout{architecture.observation_size, architecture.hidden_sizes,
                   architecture.action_size};
}

}  // namespace

StochasticPolicy::StochasticPolicy(const PolicyArchitecture& architecture, std::uint64_t seed,
                                   WeightInit init)
    : architecture_(architecture),
      network_(networkLayout(architecture)),
      distribution_(makeDistribution(architecture.distribution, architecture.action_size)),
      normalizer_(architecture.observation_size, architecture.observation_clip) {
  const bool gaussian = !distribution_->isDiscrete();
  num_parameters_ = network_.numParameters() + (gaussian ? architecture.action_size : 0);
  theta_.resize(num_parameters_);
  Eigen::VectorXd network_theta;
  network_.initialize(seed, architecture.output_scale, &network_theta, init);
  theta_.head(network_.numParameters()) = network_theta;
  if (gaussian) theta_.tail(architecture.action_size).setConstant(architecture.initial_log_std);

  normalized_.setZero(observationSize());
  // One forward pass sizes the single-sample buffers, so act() never allocates.
  network_.forward(theta_.head(network_.numParameters()), normalized_, &single_workspace_,
                   &single_output_);
}

void StochasticPolicy::setTheta(const Eigen::Ref<const Eigen::VectorXd>& theta) {
  checkTheta(theta.size(), "setTheta");
  if (!theta.allFinite()) {
    throw std::invalid_argument("StochasticPolicy::setTheta: theta has a non-finite entry");
  }
  theta_ = theta;
}

void StochasticPolicy::distributions(
    const Eigen::Ref<const Eigen::VectorXd>& theta,
    const Eigen::Ref<const Eigen::MatrixXd>& normalized_observations,
    Eigen::MatrixXd* params) const {
  PolicyWorkspace workspace;
  distributions(theta, normalized_observations, &workspace, params);
}

template <typename Scalar>
void StochasticPolicy::distributionsImpl(
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& theta,
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& observations,
    BasicPolicyWorkspace<Scalar>* workspace,
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>* params) const {
  checkTheta(theta.size(), "distributions");
  const int p = network_.numParameters();
  if (isDiscrete()) {
    network_.forward(theta.head(p), observations, &workspace->network, params);
    return;
  }
  const int d = architecture_.action_size;
  network_.forward(theta.head(p), observations, &workspace->network, &workspace->network_output);
  const Eigen::Index n = observations.cols();
  if (params->rows() != 2 * d || params->cols() != n) params->resize(2 * d, n);
  // No columns, no data pointer: a row block of it would offset a null pointer (UB;
  // found by trajectory_batch_fuzz).
  if (n == 0) return;
  params->topRows(d) = workspace->network_output;
  params->bottomRows(d).colwise() = theta.tail(d);
}

template <typename Scalar>
void StochasticPolicy::distributionJvpImpl(
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& theta,
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& tangent,
    BasicPolicyWorkspace<Scalar>* workspace,
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>* param_tangents) const {
  checkTheta(theta.size(), "distributionJvp");
  checkTheta(tangent.size(), "distributionJvp (tangent)");
  const int p = network_.numParameters();
  if (isDiscrete()) {
    network_.jvp(theta.head(p), tangent.head(p), &workspace->network, param_tangents);
    return;
  }
  const int d = architecture_.action_size;
  network_.jvp(theta.head(p), tangent.head(p), &workspace->network, &workspace->network_output);
  const Eigen::Index n = workspace->network_output.cols();
  if (param_tangents->rows() != 2 * d || param_tangents->cols() != n) {
    param_tangents->resize(2 * d, n);
  }
  param_tangents->topRows(d) = workspace->network_output;
  // log_std is theta's tail itself: its tangent is the tangent's tail at every sample.
  param_tangents->bottomRows(d).colwise() = tangent.tail(d);
}

template <typename Scalar>
void StochasticPolicy::distributionVjpImpl(
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& theta,
    const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& cotangents,
    BasicPolicyWorkspace<Scalar>* workspace,
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1>* gradient) const {
  checkTheta(theta.size(), "distributionVjp");
  if (cotangents.rows() != distributionSize()) {
    throw std::invalid_argument("StochasticPolicy::distributionVjp: cotangents have " +
                                std::to_string(cotangents.rows()) + " rows, expected " +
                                std::to_string(distributionSize()));
  }
  const int p = network_.numParameters();
  if (isDiscrete()) {
    network_.vjp(theta.head(p), cotangents, &workspace->network, gradient);
    return;
  }
  const int d = architecture_.action_size;
  network_.vjp(theta.head(p), cotangents.topRows(d), &workspace->network,
               &workspace->network_gradient);
  if (gradient->size() != num_parameters_) gradient->resize(num_parameters_);
  gradient->head(p) = workspace->network_gradient;
  gradient->tail(d) = cotangents.bottomRows(d).rowwise().sum();
}

void StochasticPolicy::distributions(
    const Eigen::Ref<const Eigen::VectorXd>& theta,
    const Eigen::Ref<const Eigen::MatrixXd>& normalized_observations, PolicyWorkspace* workspace,
    Eigen::MatrixXd* params) const {
  distributionsImpl<double>(theta, normalized_observations, workspace, params);
}

void StochasticPolicy::distributions(
    const Eigen::Ref<const Eigen::VectorXf>& theta,
    const Eigen::Ref<const Eigen::MatrixXf>& normalized_observations, PolicyWorkspaceF* workspace,
    Eigen::MatrixXf* params) const {
  distributionsImpl<float>(theta, normalized_observations, workspace, params);
}

void StochasticPolicy::distributionJvp(const Eigen::Ref<const Eigen::VectorXd>& theta,
                                       const Eigen::Ref<const Eigen::VectorXd>& tangent,
                                       PolicyWorkspace* workspace,
                                       Eigen::MatrixXd* param_tangents) const {
  distributionJvpImpl<double>(theta, tangent, workspace, param_tangents);
}

void StochasticPolicy::distributionJvp(const Eigen::Ref<const Eigen::VectorXf>& theta,
                                       const Eigen::Ref<const Eigen::VectorXf>& tangent,
                                       PolicyWorkspaceF* workspace,
                                       Eigen::MatrixXf* param_tangents) const {
  distributionJvpImpl<float>(theta, tangent, workspace, param_tangents);
}

void StochasticPolicy::distributionVjp(const Eigen::Ref<const Eigen::VectorXd>& theta,
                                       const Eigen::Ref<const Eigen::MatrixXd>& cotangents,
                                       PolicyWorkspace* workspace,
                                       Eigen::VectorXd* gradient) const {
  distributionVjpImpl<double>(theta, cotangents, workspace, gradient);
}

void StochasticPolicy::distributionVjp(const Eigen::Ref<const Eigen::VectorXf>& theta,
                                       const Eigen::Ref<const Eigen::MatrixXf>& cotangents,
                                       PolicyWorkspaceF* workspace,
                                       Eigen::VectorXf* gradient) const {
  distributionVjpImpl<float>(theta, cotangents, workspace, gradient);
}

void StochasticPolicy::singleForward(const Eigen::Ref<const Eigen::VectorXd>& observation) {
  normalizer_.normalize(observation, &normalized_);
  network_.forward(theta_.head(network_.numParameters()), normalized_, &single_workspace_,
                   &single_output_);
}

void StochasticPolicy::act(const Eigen::Ref<const Eigen::VectorXd>& observation,
                           const Eigen::Ref<const Eigen::VectorXd>& noise,
                           Eigen::Ref<Eigen::VectorXd> distribution,
                           Eigen::Ref<Eigen::VectorXd> action) {
  if (distribution.size() != distributionSize()) {
    throw std::invalid_argument("StochasticPolicy::act: distribution needs " +
                                std::to_string(distributionSize()) + " entries, got " +
                                std::to_string(distribution.size()));
  }
  singleForward(observation);
  const int outputs = network_.outputSize();
  distribution.head(outputs) = single_output_.col(0);
  if (!isDiscrete()) distribution.tail(outputs) = theta_.tail(outputs);
  distribution_->sample(distribution, noise, action);
}

void StochasticPolicy::meanAction(const Eigen::Ref<const Eigen::VectorXd>& observation,
                                  Eigen::Ref<Eigen::VectorXd> action) {
  singleForward(observation);
  if (isDiscrete()) {
    distribution_->mode(single_output_.col(0), action);
  } else if (action.size() != actionSize()) {
    throw std::invalid_argument("StochasticPolicy::meanAction: action needs " +
                                std::to_string(actionSize()) + " entries, got " +
                                std::to_string(action.size()));
  } else {
    action = single_output_.col(0);
  }
}

void StochasticPolicy::checkTheta(Eigen::Index size, const char* what) const {
  if (size != num_parameters_) {
    throw std::invalid_argument(std::string("StochasticPolicy::") + what + ": got " +
                                std::to_string(size) + " parameters, expected " +
                                std::to_string(num_parameters_));
  }
}

}  // namespace trpo_ros
