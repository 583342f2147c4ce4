#include "trpo_ros/core/mlp.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <Eigen/QR>

#include "trpo_ros/core/normal_source.h"

namespace trpo_ros {

namespace {

template <typename Scalar>
using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <typename Scalar>
using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

// Resizes only when the shape changes, so a sized workspace is reused without allocation.
template <typename Scalar>
void ensureSize(Matrix<Scalar>* m, Eigen::Index rows, Eigen::Index cols) {
  if (m->rows() != rows || m->cols() != cols) m->resize(rows, cols);
}


}  // namespace

Mlp::Mlp(const MlpLayout& layout) : layout_(layout) {
  if (layout.input_size < 1 || layout.output_size < 1) {
    throw std::invalid_argument("Mlp: input_size and output_size must be positive, got " +
                                std::to_string(layout.input_size) + " and " +
                                std::to_string(layout.output_size));
  }
  sizes_.push_back(layout.input_size);
  for (int h : layout.hidden_sizes) {
    if (h < 1)
      throw std::invalid_argument("Mlp: hidden layer size must be positive, got " +
                                  std::to_string(h));
    sizes_.push_back(h);
  }
  sizes_.push_back(layout.output_size);
  for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
    offsets_.push_back(num_parameters_);
    num_parameters_ += sizes_[l + 1] * (sizes_[l] + 1);
  }
}

void Mlp::checkThetaSize(Eigen::Index size) const {
  if (size != num_parameters_) {
    throw std::invalid_argument("Mlp: theta has " + std::to_string(size) +
                                " entries, the network has " + std::to_string(num_parameters_) +
                                " parameters");
  }
}

template <typename Scalar>
void Mlp::checkCached(const BasicMlpWorkspace<Scalar>& workspace, Eigen::Index columns) const {
  if (workspace.batch_size == 0 || static_cast<int>(workspace.layer_inputs.size()) != numLayers() ||
      workspace.layer_inputs[0].rows() != inputSize()) {
    throw std::invalid_argument("Mlp: the workspace holds no forward pass of this network");
  }
  if (columns != workspace.batch_size) {
    throw std::invalid_argument("Mlp: " + std::to_string(columns) +
                                " columns given, the cached forward pass has " +
                                std::to_string(workspace.batch_size));
  }
}

void Mlp::initialize(std::uint64_t seed, double output_scale, Eigen::VectorXd* theta,
                     WeightInit init) const {
  theta->setZero(num_parameters_);
  NormalSource normal(seed);
  for (int l = 0; l < numLayers(); ++l) {
    const int rows = layerOutputSize(l);
    const int cols = layerInputSize(l);
    Eigen::Map<Eigen::MatrixXd> w(theta->data() + offsets_[l], rows, cols);
    for (int j = 0; j < cols; ++j) {
      for (int i = 0; i < rows; ++i) w(i, j) = normal.next();
    }
    const bool output_layer = l + 1 == numLayers();
    if (init == WeightInit::kNormc) {
      const double scale = output_layer ? output_scale : 1.0;
      for (int i = 0; i < rows; ++i) w.row(i) *= scale / w.row(i).norm();
      continue;
    }
    // torch.nn.init.orthogonal_: Q of the QR of the tall one of W and W^T, each column's
    // sign that of R's diagonal (so Q is unique and uniformly distributed).
    const bool wide = rows < cols;
    const Eigen::MatrixXd tall = wide ? Eigen::MatrixXd(w.transpose()) : Eigen::MatrixXd(w);
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(tall);
    Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(tall.rows(), tall.cols());
    for (Eigen::Index j = 0; j < q.cols(); ++j) {
      if (qr.matrixQR()(j, j) < 0.0) q.col(j) = -q.col(j);
    }
    const double gain = output_layer ? output_scale : std::sqrt(2.0);
    if (wide) {
      w = gain * q.transpose();
    } else {
      w = gain * q;
    }
  }
}

template <typename Scalar>
void Mlp::forwardImpl(const Eigen::Ref<const Vector<Scalar>>& theta,
                      const Eigen::Ref<const Matrix<Scalar>>& inputs,
                      BasicMlpWorkspace<Scalar>* workspace, Matrix<Scalar>* outputs) const {
  checkThetaSize(theta.size());
  if (inputs.rows() != inputSize()) {
    throw std::invalid_argument("Mlp::forward: inputs have " + std::to_string(inputs.rows()) +
                                " rows, the network takes " + std::to_string(inputSize()));
  }
  const Eigen::Index n = inputs.cols();
  const int layers = numLayers();
  // Only the activations here: vjp and jvp size their own scratch on first use, so a
  // forward-only pass (the line search) touches a third of the memory.
  workspace->layer_inputs.resize(layers);
  for (int l = 0; l < layers; ++l) ensureSize(&workspace->layer_inputs[l], layerInputSize(l), n);
  workspace->batch_size = static_cast<int>(n);
  ensureSize(outputs, outputSize(), n);
  if (n == 0) return;

  workspace->layer_inputs[0] = inputs;
  for (int l = 0; l < layers; ++l) {
    const int rows = layerOutputSize(l);
    const int cols = layerInputSize(l);
    const Eigen::Map<const Matrix<Scalar>> w(theta.data() + offsets_[l], rows, cols);
    const Eigen::Map<const Vector<Scalar>> b(theta.data() + offsets_[l] + rows * cols, rows);
    Matrix<Scalar>& out = (l + 1 == layers) ? *outputs : workspace->layer_inputs[l + 1];
    // The bias first, then the product added to it: no zeroing pass over `out` before
    // the GEMM and no bias pass after it, and the same sums (b + Wx, Wx added once).
    out.colwise() = b;
    out.noalias() += w * workspace->layer_inputs[l];
    // tanh(h) = 1 - 2 / (exp(2h) + 1) in double: Eigen vectorises exp but not tanh for
    // double, and this form is 3x faster at an absolute error below 1e-15 (exp overflow
    // gives 1). Float has Eigen's vectorised tanh, 1.4x (AVX-512) to 2.7x (SSE2) faster
    // than this form here at the same error (2e-7).
    if (l + 1 < layers) {
      if constexpr (std::is_same_v<Scalar, float>) {
        out.array() = out.array().tanh();
      } else {
        out.array() = Scalar(1) - Scalar(2) / ((Scalar(2) * out.array()).exp() + Scalar(1));
      }
    }
  }
}

template <typename Scalar>
void Mlp::vjpImpl(const Eigen::Ref<const Vector<Scalar>>& theta,
                  const Eigen::Ref<const Matrix<Scalar>>& output_cotangents,
                  BasicMlpWorkspace<Scalar>* workspace, Vector<Scalar>* gradient,
                  Matrix<Scalar>* input_gradient) const {
  checkThetaSize(theta.size());
  checkCached(*workspace, output_cotangents.cols());
  if (output_cotangents.rows() != outputSize()) {
    throw std::invalid_argument("Mlp::vjp: cotangents have " +
                                std::to_string(output_cotangents.rows()) + " rows, expected " +
                                std::to_string(outputSize()));
  }
  if (gradient->size() != num_parameters_) gradient->resize(num_parameters_);
  const int layers = numLayers();
  workspace->cotangents.resize(layers);
  for (int l = 0; l < layers; ++l) {
    ensureSize(&workspace->cotangents[l], layerOutputSize(l), workspace->batch_size);
  }
  workspace->cotangents[layers - 1] = output_cotangents;
  for (int l = layers - 1; l >= 0; --l) {
    const int rows = layerOutputSize(l);
    const int cols = layerInputSize(l);
    const Matrix<Scalar>& delta = workspace->cotangents[l];  // dL/d(pre-activation of l)
    const Matrix<Scalar>& x = workspace->layer_inputs[l];
    Eigen::Map<Matrix<Scalar>> grad_w(gradient->data() + offsets_[l], rows, cols);
    Eigen::Map<Vector<Scalar>> grad_b(gradient->data() + offsets_[l] + rows * cols, rows);
    // dW = delta x^T sums over the batch. Eigen's GEMM takes its packing buffers from the
    // heap once the inner dimension (here N) makes them exceed EIGEN_STACK_ALLOCATION_LIMIT;
    // summing over column chunks keeps them on the stack, so backprop allocates nothing.
    const Eigen::Index chunk = std::max<Eigen::Index>(
        1, EIGEN_STACK_ALLOCATION_LIMIT / sizeof(Scalar) / std::max(rows, cols));
    grad_w.setZero();
    for (Eigen::Index start = 0; start < delta.cols(); start += chunk) {
      const Eigen::Index width = std::min(chunk, delta.cols() - start);
      grad_w.noalias() += delta.middleCols(start, width) * x.middleCols(start, width).transpose();
    }
    grad_b.noalias() = delta.rowwise().sum();
    const Eigen::Map<const Matrix<Scalar>> w(theta.data() + offsets_[l], rows, cols);
    if (l > 0) {
      // Through W, then through tanh: d tanh(h) = 1 - tanh(h)^2, tanh(h) cached as x.
      Matrix<Scalar>& prev = workspace->cotangents[l - 1];
      prev.noalias() = w.transpose() * delta;
      prev.array() *= Scalar(1) - x.array().square();
    } else if (input_gradient != nullptr) {
      ensureSize(input_gradient, cols, delta.cols());
      input_gradient->noalias() = w.transpose() * delta;
    }
  }
}

template <typename Scalar>
void Mlp::jvpImpl(const Eigen::Ref<const Vector<Scalar>>& theta,
                  const Eigen::Ref<const Vector<Scalar>>& tangent,
                  BasicMlpWorkspace<Scalar>* workspace, Matrix<Scalar>* output_tangents) const {
  checkThetaSize(theta.size());
  checkCached(*workspace, workspace->batch_size);
  if (tangent.size() != num_parameters_) {
    throw std::invalid_argument("Mlp::jvp: tangent has " + std::to_string(tangent.size()) +
                                " entries, expected " + std::to_string(num_parameters_));
  }
  const int layers = numLayers();
  ensureSize(output_tangents, outputSize(), workspace->batch_size);
  workspace->tangents.resize(layers - 1);  // the last layer's tangent is output_tangents
  for (int l = 0; l + 1 < layers; ++l) {
    ensureSize(&workspace->tangents[l], layerOutputSize(l), workspace->batch_size);
  }
  for (int l = 0; l < layers; ++l) {
    const int rows = layerOutputSize(l);
    const int cols = layerInputSize(l);
    const Eigen::Map<const Matrix<Scalar>> w(theta.data() + offsets_[l], rows, cols);
    const Eigen::Map<const Matrix<Scalar>> dw(tangent.data() + offsets_[l], rows, cols);
    const Eigen::Map<const Vector<Scalar>> db(tangent.data() + offsets_[l] + rows * cols, rows);
    Matrix<Scalar>& dh = (l + 1 == layers) ? *output_tangents : workspace->tangents[l];
    // d(W x + b) = dW x + W dx + db; dx of layer 0 is zero (inputs are data).
    dh.noalias() = dw * workspace->layer_inputs[l];
    if (l > 0) dh.noalias() += w * workspace->tangents[l - 1];
    dh.colwise() += db;
    if (l + 1 < layers) {
      // Tangent of tanh(h): (1 - tanh(h)^2) dh, tanh(h) cached as the next layer's input.
      dh.array() *= Scalar(1) - workspace->layer_inputs[l + 1].array().square();
    }
  }
}

void Mlp::forward(const Eigen::Ref<const Eigen::VectorXd>& theta,
                  const Eigen::Ref<const Eigen::MatrixXd>& inputs, MlpWorkspace* workspace,
                  Eigen::MatrixXd* outputs) const {
  forwardImpl<double>(theta, inputs, workspace, outputs);
}

void Mlp::forward(const Eigen::Ref<const Eigen::VectorXf>& theta,
                  const Eigen::Ref<const Eigen::MatrixXf>& inputs, MlpWorkspaceF* workspace,
                  Eigen::MatrixXf* outputs) const {
  forwardImpl<float>(theta, inputs, workspace, outputs);
}

void Mlp::forward(const Eigen::Ref<const Eigen::VectorXd>& theta,
                  const Eigen::Ref<const Eigen::MatrixXd>& inputs, Eigen::MatrixXd* outputs) const {
  MlpWorkspace workspace;
  forward(theta, inputs, &workspace, outputs);
}

void Mlp::vjp(const Eigen::Ref<const Eigen::VectorXd>& theta,
              const Eigen::Ref<const Eigen::MatrixXd>& output_cotangents, MlpWorkspace* workspace,
              Eigen::VectorXd* gradient, Eigen::MatrixXd* input_gradient) const {
  vjpImpl<double>(theta, output_cotangents, workspace, gradient, input_gradient);
}

void Mlp::vjp(const Eigen::Ref<const Eigen::VectorXf>& theta,
              const Eigen::Ref<const Eigen::MatrixXf>& output_cotangents, MlpWorkspaceF* workspace,
              Eigen::VectorXf* gradient, Eigen::MatrixXf* input_gradient) const {
  vjpImpl<float>(theta, output_cotangents, workspace, gradient, input_gradient);
}

void Mlp::jvp(const Eigen::Ref<const Eigen::VectorXd>& theta,
              const Eigen::Ref<const Eigen::VectorXd>& tangent, MlpWorkspace* workspace,
              Eigen::MatrixXd* output_tangents) const {
  jvpImpl<double>(theta, tangent, workspace, output_tangents);
}

void Mlp::jvp(const Eigen::Ref<const Eigen::VectorXf>& theta,
              const Eigen::Ref<const Eigen::VectorXf>& tangent, MlpWorkspaceF* workspace,
              Eigen::MatrixXf* output_tangents) const {
  jvpImpl<float>(theta, tangent, workspace, output_tangents);
}

}  // namespace trpo_ros
