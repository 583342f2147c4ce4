#pragma once
/// @file mlp.h
/// Multilayer perceptron with all parameters in one flat vector (Drake's
/// MultilayerPerceptron layout), batched forward pass, reverse mode (vjp) and forward
/// mode (jvp) products. One sample per column.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace trpo_ros {

/// Sizes of a network: tanh hidden layers, linear output layer.
struct MlpLayout {
  int input_size = 0;             ///< floats per input column
  std::vector<int> hidden_sizes;  ///< tanh layers in order; empty = one linear (affine) map
  int output_size = 0;            ///< floats per output column
};

/// How Mlp::initialize draws the weights.
enum class WeightInit {
  /// Every row of W_l from N(0, I), scaled to norm 1 (hidden layers) or output_scale
  /// (output layer): "normc", as modular_rl and Spinning Up.
  kNormc,
  /// Orthogonal W_l (orthonormal rows, or columns when a layer has more outputs than
  /// inputs) times a gain: sqrt(2) in hidden layers, output_scale in the output layer;
  /// sb3's ortho_init (torch.nn.init.orthogonal_ with the policies' gains).
  kOrthogonal,
};

/// Buffers of one batch: the forward pass's activations, kept so that vjp and jvp reuse
/// them, and the scratch those products need. Sized by Mlp::forward (activations) and
/// the first vjp / jvp (their scratch) for a batch of N columns; later calls with the
/// same N allocate nothing. Scalar: double, or float
/// for the single-precision Fisher-vector products (fisher.h).
template <typename Scalar>
struct BasicMlpWorkspace {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  /// layer_inputs[l]: input of affine layer l (in_l x N); [0] is a copy of the batch,
  /// [l > 0] = tanh of the previous layer's pre-activation.
  std::vector<Matrix> layer_inputs;
  std::vector<Matrix> cotangents;  ///< backprop scratch, out_l x N per layer
  std::vector<Matrix> tangents;    ///< forward-mode scratch, out_l x N per hidden layer
  int batch_size = 0;              ///< N of the cached forward pass (0: none yet)
};
using MlpWorkspace = BasicMlpWorkspace<double>;
using MlpWorkspaceF = BasicMlpWorkspace<float>;

/// y = W_L tanh(... tanh(W_0 x + b_0) ...) + b_L.
///
/// Parameter vector layout, layer l = 0..L in order: W_l (out_l x in_l, column-major),
/// then b_l (out_l). numParameters() = sum_l out_l * (in_l + 1).
class Mlp {
 public:
  /// @throws std::invalid_argument if a size is not positive.
  explicit Mlp(const MlpLayout& layout);

  int numParameters() const { return num_parameters_; }
  int inputSize() const { return layout_.input_size; }
  int outputSize() const { return layout_.output_size; }
  const MlpLayout& layout() const { return layout_; }
  /// Number of affine maps (hidden layers + 1).
  int numLayers() const { return static_cast<int>(offsets_.size()); }

  /// Writes initial parameters: the weights as `init` says, biases 0. An output layer
  /// with no more rows than columns has rows of norm `output_scale` either way (0.01
  /// keeps the initial output near 0). Deterministic given the seed.
  void initialize(std::uint64_t seed, double output_scale, Eigen::VectorXd* theta,
                  WeightInit init = WeightInit::kNormc) const;

  /// Batch forward pass. inputs: inputSize() x N; outputs: resized to outputSize() x N.
  /// Fills `workspace` so that vjp/jvp at the same theta can follow.
  void forward(const Eigen::Ref<const Eigen::VectorXd>& theta,
               const Eigen::Ref<const Eigen::MatrixXd>& inputs, MlpWorkspace* workspace,
               Eigen::MatrixXd* outputs) const;

  /// Convenience forward pass with its own temporary workspace (allocates).
  void forward(const Eigen::Ref<const Eigen::VectorXd>& theta,
               const Eigen::Ref<const Eigen::MatrixXd>& inputs, Eigen::MatrixXd* outputs) const;

  /// Vector-Jacobian product (backprop) through the pass cached in `workspace`:
  /// gradient = sum_n (dy_n/dtheta)^T c_n, c = output_cotangents (outputSize() x N).
  /// gradient: numParameters(), overwritten. input_gradient (optional): inputSize() x N,
  /// column n = (dy_n/dx_n)^T c_n. Allocates nothing once the workspace is sized.
  void vjp(const Eigen::Ref<const Eigen::VectorXd>& theta,
           const Eigen::Ref<const Eigen::MatrixXd>& output_cotangents, MlpWorkspace* workspace,
           Eigen::VectorXd* gradient, Eigen::MatrixXd* input_gradient = nullptr) const;

  /// Jacobian-vector product (forward mode) through the cached pass:
  /// output_tangents column n = (dy_n/dtheta) tangent, outputSize() x N (resized).
  /// Allocates nothing once the workspace and output are sized.
  void jvp(const Eigen::Ref<const Eigen::VectorXd>& theta,
           const Eigen::Ref<const Eigen::VectorXd>& tangent, MlpWorkspace* workspace,
           Eigen::MatrixXd* output_tangents) const;

  /// Single-precision versions of forward, vjp and jvp (same contracts), for the
  /// Fisher-vector product: float halves the time of its matrix products.
  void forward(const Eigen::Ref<const Eigen::VectorXf>& theta,
               const Eigen::Ref<const Eigen::MatrixXf>& inputs, MlpWorkspaceF* workspace,
               Eigen::MatrixXf* outputs) const;
  void vjp(const Eigen::Ref<const Eigen::VectorXf>& theta,
           const Eigen::Ref<const Eigen::MatrixXf>& output_cotangents, MlpWorkspaceF* workspace,
           Eigen::VectorXf* gradient, Eigen::MatrixXf* input_gradient = nullptr) const;
  void jvp(const Eigen::Ref<const Eigen::VectorXf>& theta,
           const Eigen::Ref<const Eigen::VectorXf>& tangent, MlpWorkspaceF* workspace,
           Eigen::MatrixXf* output_tangents) const;

  /// Offset of W_l in theta; b_l follows at weightOffset(l) + out_l * in_l.
  int weightOffset(int layer) const { return offsets_[layer]; }
  int layerInputSize(int layer) const { return sizes_[layer]; }
  int layerOutputSize(int layer) const { return sizes_[layer + 1]; }

 private:
  // One implementation for both scalar types (mlp.cpp instantiates double and float).
  template <typename Scalar>
  void forwardImpl(
      const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& theta,
      const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& inputs,
      BasicMlpWorkspace<Scalar>* workspace,
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>* outputs) const;
  template <typename Scalar>
  void vjpImpl(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& theta,
               const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>&
                   output_cotangents,
               BasicMlpWorkspace<Scalar>* workspace,
               Eigen::Matrix<Scalar, Eigen::Dynamic, 1>* gradient,
               Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>* input_gradient) const;
  template <typename Scalar>
  void jvpImpl(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& theta,
               const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& tangent,
               BasicMlpWorkspace<Scalar>* workspace,
               Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>* output_tangents) const;
  void checkThetaSize(Eigen::Index size) const;
  template <typename Scalar>
  void checkCached(const BasicMlpWorkspace<Scalar>& workspace, Eigen::Index columns) const;

  MlpLayout layout_;
  std::vector<int> sizes_;    ///< input, hidden..., output
  std::vector<int> offsets_;  ///< start of W_l per layer
  int num_parameters_ = 0;
};

}  // namespace trpo_ros
