#pragma once
/// @file value_function.h
/// State-value baseline V(s) for GAE: an MLP on normalised observations, fitted by
/// Adam on shuffled minibatches.
///
/// Why Adam minibatches rather than modular_rl's L-BFGS (25 iterations, L2 1e-3,
/// mixfrac 0.1): each Adam step moves every weight by at most about the learning rate,
/// so a fit cannot blow up (L-BFGS weights going NaN is a reported failure,
/// mjacar/pytorch-trpo #3), its cost is fixed and known, and its state (moments, step
/// count) is small and exactly serialisable for checkpoints. Baselines, SB3 and
/// Tianshou fit their TRPO critics this way.
///
/// Targets are standardised: the network predicts z and V = target_mean + target_std z.
/// Each fit sets target_mean and target_std from its targets and rescales the output
/// layer so that V is unchanged by the new statistics (PopArt, van Hasselt et al.
/// 2016); a learning rate of 1e-3 then suits returns of any magnitude.
///
/// Precision: by default the fit's minibatch forward and backward passes run in float
/// (twice the SIMD width: the fit is most of the learner's CPU time), on a float copy of
/// the double parameters taken before each step; the Adam update, the parameters and
/// their moments stay double, so checkpoints keep their format and the steps' rounding
/// does not accumulate in the weights. The fit's loss statistics are computed in float
/// too; predict() and loss() are double throughout.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/core/block_threads.h"
#include "trpo_ros/core/mlp.h"

namespace trpo_ros {

/// How the value function is built and fitted.
struct ValueFunctionSettings {
  std::vector<int> hidden_sizes = {64, 64};  ///< tanh layers (modular_rl: 64-64)
  int epochs = 5;               ///< passes over the batch per fit (baselines: 5)
  int minibatch_size = 64;      ///< samples per Adam step (baselines: 64)
  double learning_rate = 1e-3;  ///< Adam step size, in standardised target units
  double beta1 = 0.9;           ///< Adam first-moment decay
  double beta2 = 0.999;         ///< Adam second-moment decay
  double adam_epsilon = 1e-8;   ///< Adam denominator guard
  double output_scale = 1.0;    ///< row norm of the initial output layer (Mlp::initialize)
  /// Minibatch gradients in float (false: double, the fits before commit 6e371d2).
  /// Measured on a fixed problem: the same loss after a fit (value_function_test.cpp);
  /// `./trpo bench update` prints both fits' times.
  bool single_precision = true;
  /// Threads of the fit: each minibatch split into this many fixed blocks of its samples
  /// (column_blocks.h; a 128-sample minibatch makes at most 2), their forward and
  /// backward passes on as many threads, the blocks' gradients added in block order. The
  /// result depends on this number (float rounding), never on timing; 1 is one pass.
  int threads = 1;
};

/// The first setting out of its range, named as in the config with its value
/// ("epochs must be >= 1, got 0"); empty when every setting is valid.
std::string valueFunctionSettingsProblem(const ValueFunctionSettings& settings);

/// Everything that determines future predictions and fits, for checkpoints.
struct ValueFunctionState {
  Eigen::VectorXd theta;      ///< network parameters (mlp.h layout)
  Eigen::VectorXd adam_m;     ///< Adam first moments, theta.size()
  Eigen::VectorXd adam_v;     ///< Adam second moments, theta.size()
  std::uint64_t adam_steps = 0;
  double target_mean = 0.0;   ///< V = target_mean + target_std * network output
  double target_std = 1.0;    ///< > 0
  std::uint64_t fits = 0;     ///< fits done; with the seed, picks the next shuffle
  std::uint64_t seed = 0;     ///< initialisation and shuffling seed
};

/// What one fit did. Losses are mean squared errors in the targets' units.
struct ValueFitStats {
  double loss_before = 0.0;  ///< MSE of the predictions before the fit
  double loss_after = 0.0;   ///< MSE after the fit
  int steps = 0;             ///< Adam steps taken
};

/// V(s) on normalised observations. Not thread-safe (fit() reuses internal buffers).
class ValueFunction {
 public:
  /// @param observation_size floats per (normalised) observation.
  /// @param init how Mlp::initialize draws the initial weights (with `seed`).
  /// @throws std::invalid_argument on a bad setting or size.
  ValueFunction(int observation_size, const ValueFunctionSettings& settings,
                std::uint64_t seed, WeightInit init = WeightInit::kNormc);

  int observationSize() const { return network_.inputSize(); }
  int numParameters() const { return network_.numParameters(); }
  const Mlp& network() const { return network_; }
  const ValueFunctionSettings& settings() const { return settings_; }

  /// V for a batch of normalised observations (observationSize() x N); values: N.
  void predict(const Eigen::Ref<const Eigen::MatrixXd>& observations,
               Eigen::VectorXd* values) const;

  /// Fits V to `targets` (N, e.g. TD(lambda) returns) at `observations`
  /// (observationSize() x N): sets the target statistics (output preserved), then
  /// `epochs` passes of Adam steps on minibatches of min(minibatch_size, N) samples
  /// drawn without replacement (the last N mod minibatch_size of each shuffle wait
  /// for the next epoch). Allocates only when N or the minibatch size changes.
  /// @throws std::invalid_argument on a size mismatch, N = 0 or a non-finite target.
  ValueFitStats fit(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                    const Eigen::Ref<const Eigen::VectorXd>& targets);

  /// The loss minimised by fit(), in standardised target units, at parameters theta:
  ///   L(theta) = 1/(2N) sum_n (f_theta(x_n) - (y_n - target_mean) / target_std)^2,
  /// and (if gradient != nullptr) its gradient dL/dtheta (numParameters()).
  double loss(const Eigen::Ref<const Eigen::VectorXd>& theta,
              const Eigen::Ref<const Eigen::MatrixXd>& observations,
              const Eigen::Ref<const Eigen::VectorXd>& targets,
              Eigen::VectorXd* gradient = nullptr) const;

  const Eigen::VectorXd& theta() const { return state_.theta; }
  double targetMean() const { return state_.target_mean; }
  double targetStd() const { return state_.target_std; }

  const ValueFunctionState& state() const { return state_; }
  /// @throws std::invalid_argument on sizes that do not match the network, a
  ///         non-finite entry or target_std <= 0.
  void setState(const ValueFunctionState& state);

 private:
  void checkBatch(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                  const Eigen::Ref<const Eigen::VectorXd>& targets, const char* what) const;
  /// Rescales the output layer for new target statistics, keeping V unchanged.
  void setTargetStatistics(double mean, double std_dev);
  void adamStep();
  /// predict() into the given buffers, chunk by chunk (fit() passes its own).
  void predictInto(const Eigen::Ref<const Eigen::MatrixXd>& observations, MlpWorkspace* workspace,
                   Eigen::MatrixXd* outputs, Eigen::VectorXd* values) const;
  /// Mean squared error of V at the batch, in the fit's precision (fit() statistics).
  double batchLoss(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                   const Eigen::MatrixXf& observations_f,
                   const Eigen::Ref<const Eigen::VectorXd>& targets);
  /// One minibatch gradient into gradient_, in the settings' precision;
  /// observations_f: the batch in float (single precision only, else empty).
  void minibatchGradient(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                         const Eigen::MatrixXf& observations_f, int start, int batch);
  /// Block b's part of that gradient into blocks_[b].gradient (settings_.threads > 1;
  /// single precision: at theta_f_, set before).
  void blockGradient(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                     const Eigen::MatrixXf& observations_f, int start, int batch, int b);

  /// One block of a minibatch (settings_.threads > 1): its samples' columns
  /// [begin, end) of the minibatch and its buffers, in the fit's precision.
  struct FitBlock {
    Eigen::Index begin = 0, end = 0;
    Eigen::MatrixXd observations, outputs;
    MlpWorkspace workspace;
    Eigen::MatrixXf observations_f, outputs_f;
    MlpWorkspaceF workspace_f;
    Eigen::VectorXf gradient_f;
    Eigen::VectorXd gradient;
  };

  ValueFunctionSettings settings_;
  Mlp network_;
  ValueFunctionState state_;
  // fit() scratch, sized once per batch size.
  std::vector<int> order_;
  Eigen::VectorXd minibatch_targets_;  ///< standardised, double in both precisions
  Eigen::VectorXd gradient_;
  Eigen::MatrixXd minibatch_observations_;  // double precision
  Eigen::MatrixXd minibatch_outputs_;
  MlpWorkspace workspace_;
  Eigen::MatrixXf minibatch_observations_f_;  // single precision
  Eigen::MatrixXf minibatch_outputs_f_;
  Eigen::VectorXf theta_f_;
  Eigen::VectorXf gradient_f_;
  MlpWorkspaceF workspace_f_;
  std::vector<FitBlock> blocks_;
};

}  // namespace trpo_ros
