#pragma once
/// @file policy.h
/// A stochastic policy: observation normaliser -> MLP -> distribution parameters.
/// theta = [MLP parameters (mlp.h layout); log_std (d), Gaussian only]. The log-std is
/// state-independent (paper Fig. 3): the distribution parameters of sample n are
/// [mlp(x_n); log_std] (Gaussian) or mlp(x_n) (categorical logits).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/core/distribution.h"
#include "trpo_ros/core/mlp.h"
#include "trpo_ros/core/normalizer.h"

namespace trpo_ros {

/// What a policy is; the policy file and the Policy message carry these fields.
struct PolicyArchitecture {
  std::string distribution = "gaussian";  ///< "gaussian" | "categorical"
  int observation_size = 0;               ///< floats per observation
  int action_size = 0;                    ///< action dimensions, or number of actions
  std::vector<int> hidden_sizes;          ///< tanh layers; empty = linear policy
  double initial_log_std = 0.0;           ///< Gaussian log-std at initialisation
  double output_scale = 0.01;             ///< row norm of the initial output layer
  double observation_clip = 5.0;          ///< normaliser clip
};

/// Buffers of one batch for StochasticPolicy's J products: the network's cached forward
/// pass and the scratch that maps network outputs to distribution parameters. Sized by
/// the first distributions() call with a workspace; reused without allocation after.
template <typename Scalar>
struct BasicPolicyWorkspace {
  BasicMlpWorkspace<Scalar> network;
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> network_output;  ///< outputSize() x N
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> network_gradient;             ///< numNetworkParameters()
};
using PolicyWorkspace = BasicPolicyWorkspace<double>;
using PolicyWorkspaceF = BasicPolicyWorkspace<float>;  ///< single precision (fisher.h)

/// Network + distribution + normaliser, owning the current theta.
///
/// The batch methods are const and thread-safe. act() and meanAction() use internal
/// scratch buffers (allocation-free after construction) and are NOT thread-safe: use
/// one policy object per thread.
class StochasticPolicy {
 public:
  /// Builds the network and draws the initial theta (Mlp::initialize with `seed` and
  /// `init`, log-std = initial_log_std). @throws std::invalid_argument on a bad
  /// architecture.
  explicit StochasticPolicy(const PolicyArchitecture& architecture, std::uint64_t seed = 0,
                            WeightInit init = WeightInit::kNormc);

  const PolicyArchitecture& architecture() const { return architecture_; }
  const Mlp& network() const { return network_; }
  const Distribution& distribution() const { return *distribution_; }

  int numParameters() const { return num_parameters_; }
  int numNetworkParameters() const { return network_.numParameters(); }
  const Eigen::VectorXd& theta() const { return theta_; }
  /// @throws std::invalid_argument on a size mismatch or non-finite entry.
  void setTheta(const Eigen::Ref<const Eigen::VectorXd>& theta);

  ObservationNormalizer& normalizer() { return normalizer_; }
  const ObservationNormalizer& normalizer() const { return normalizer_; }

  int observationSize() const { return architecture_.observation_size; }
  int actionSize() const { return distribution_->actionSize(); }  ///< floats per action
  int distributionSize() const { return distribution_->paramSize(); }
  int noiseSize() const { return distribution_->noiseSize(); }
  bool isDiscrete() const { return distribution_->isDiscrete(); }

  /// Distribution parameters for a batch of normalised observations (obs x N) at an
  /// arbitrary theta; params: distributionSize() x N (resized).
  void distributions(const Eigen::Ref<const Eigen::VectorXd>& theta,
                     const Eigen::Ref<const Eigen::MatrixXd>& normalized_observations,
                     Eigen::MatrixXd* params) const;
  /// Same, keeping the network's forward pass in `workspace` for the J products below.
  void distributions(const Eigen::Ref<const Eigen::VectorXd>& theta,
                     const Eigen::Ref<const Eigen::MatrixXd>& normalized_observations,
                     PolicyWorkspace* workspace, Eigen::MatrixXd* params) const;

  /// J v: tangent of the distribution parameters (D x N, resized) along the parameter
  /// direction `tangent` (numParameters()), at the pass cached in `workspace`
  /// (theta must be the one given to distributions()). Allocates nothing once sized.
  void distributionJvp(const Eigen::Ref<const Eigen::VectorXd>& theta,
                       const Eigen::Ref<const Eigen::VectorXd>& tangent, PolicyWorkspace* workspace,
                       Eigen::MatrixXd* param_tangents) const;
  /// J^T c: gradient (numParameters(), overwritten) = sum_n J_n^T c_n for cotangents of
  /// the distribution parameters (D x N), at the pass cached in `workspace`.
  /// Allocates nothing once sized.
  void distributionVjp(const Eigen::Ref<const Eigen::VectorXd>& theta,
                       const Eigen::Ref<const Eigen::MatrixXd>& cotangents,
                       PolicyWorkspace* workspace, Eigen::VectorXd* gradient) const;

  /// Single-precision versions of the three calls above (same contracts), for the
  /// Fisher-vector product; theta here is a float copy of the parameters.
  void distributions(const Eigen::Ref<const Eigen::VectorXf>& theta,
                     const Eigen::Ref<const Eigen::MatrixXf>& normalized_observations,
                     PolicyWorkspaceF* workspace, Eigen::MatrixXf* params) const;
  void distributionJvp(const Eigen::Ref<const Eigen::VectorXf>& theta,
                       const Eigen::Ref<const Eigen::VectorXf>& tangent,
                       PolicyWorkspaceF* workspace, Eigen::MatrixXf* param_tangents) const;
  void distributionVjp(const Eigen::Ref<const Eigen::VectorXf>& theta,
                       const Eigen::Ref<const Eigen::MatrixXf>& cotangents,
                       PolicyWorkspaceF* workspace, Eigen::VectorXf* gradient) const;

  /// One RAW observation -> normalise -> distribution parameters (distributionSize())
  /// and a sampled action (actionSize()) with explicit noise (noiseSize()), at theta().
  /// Not thread-safe; allocation-free.
  void act(const Eigen::Ref<const Eigen::VectorXd>& observation,
           const Eigen::Ref<const Eigen::VectorXd>& noise, Eigen::Ref<Eigen::VectorXd> distribution,
           Eigen::Ref<Eigen::VectorXd> action);
  /// One RAW observation -> the mean action (Gaussian) or argmax (categorical).
  /// Not thread-safe; allocation-free.
  void meanAction(const Eigen::Ref<const Eigen::VectorXd>& observation,
                  Eigen::Ref<Eigen::VectorXd> action);

 private:
  /// Normalises one raw observation and runs the network on it into single_output_.
  void singleForward(const Eigen::Ref<const Eigen::VectorXd>& observation);
  void checkTheta(Eigen::Index size, const char* what) const;
  // One implementation of the batch calls for both scalar types (policy.cpp).
  template <typename Scalar>
  void distributionsImpl(
      const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& theta,
      const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& observations,
      BasicPolicyWorkspace<Scalar>* workspace,
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>* params) const;
  template <typename Scalar>
  void distributionJvpImpl(
      const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& theta,
      const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& tangent,
      BasicPolicyWorkspace<Scalar>* workspace,
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>* param_tangents) const;
  template <typename Scalar>
  void distributionVjpImpl(
      const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& theta,
      const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& cotangents,
      BasicPolicyWorkspace<Scalar>* workspace,
      Eigen::Matrix<Scalar, Eigen::Dynamic, 1>* gradient) const;

  PolicyArchitecture architecture_;
  Mlp network_;
  std::shared_ptr<const Distribution> distribution_;
  ObservationNormalizer normalizer_;
  int num_parameters_;
  Eigen::VectorXd theta_;
  // Scratch of act()/meanAction(), sized in the constructor.
  Eigen::VectorXd normalized_;
  MlpWorkspace single_workspace_;
  Eigen::MatrixXd single_output_;  ///< network output, outputSize() x 1
};

}  // namespace trpo_ros
