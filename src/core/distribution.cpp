#include "trpo_ros/core/distribution.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace trpo_ros {

namespace {

const double kLog2Pi = std::log(2.0 * M_PI);

template <typename Derived>
void ensureSize(Eigen::PlainObjectBase<Derived>* m, Eigen::Index rows, Eigen::Index cols) {
  if (m->rows() != rows || m->cols() != cols) m->resize(rows, cols);
}

template <typename A, typename B>
void checkSameShape(const A& a, const B& b, const char* what) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    throw std::invalid_argument(std::string(what) + ": shapes differ (" + std::to_string(a.rows()) +
                                "x" + std::to_string(a.cols()) + " vs " + std::to_string(b.rows()) +
                                "x" + std::to_string(b.cols()) + ")");
  }
}

// log sum_k exp(z_k), shifted by the max for stability.
template <typename Column>
double logSumExp(const Column& z) {
  const double m = z.maxCoeff();
  return m + std::log((z.array() - m).exp().sum());
}

}  // namespace

void Distribution::checkParamRows(Eigen::Index rows, const char* what) const {
  if (rows != paramSize()) {
    throw std::invalid_argument(name() + " " + what + ": parameters have " + std::to_string(rows) +
                                " rows, expected " + std::to_string(paramSize()));
  }
}

void Distribution::checkActions(const Eigen::Ref<const Eigen::MatrixXd>& params,
                                const Eigen::Ref<const Eigen::MatrixXd>& actions) const {
  checkParams(params, "logProb");
  if (actions.rows() != actionSize() || actions.cols() != params.cols()) {
    throw std::invalid_argument(name() + ": actions are " + std::to_string(actions.rows()) + "x" +
                                std::to_string(actions.cols()) + ", expected " +
                                std::to_string(actionSize()) + "x" + std::to_string(params.cols()));
  }
}

// ---------------------------------------------------------------- DiagonalGaussian

DiagonalGaussian::DiagonalGaussian(int dimension) : dimension_(dimension) {
  if (dimension < 1) {
    throw std::invalid_argument("DiagonalGaussian: dimension must be positive, got " +
                                std::to_string(dimension));
  }
}

void DiagonalGaussian::logProb(const Eigen::Ref<const Eigen::MatrixXd>& params,
                               const Eigen::Ref<const Eigen::MatrixXd>& actions,
                               Eigen::VectorXd* log_prob) const {
  checkActions(params, actions);
  const int d = dimension_;
  log_prob->resize(params.cols());
  for (Eigen::Index n = 0; n < params.cols(); ++n) {
    const auto mu = params.col(n).head(d).array();
    const auto log_std = params.col(n).tail(d).array();
    const double quad = ((actions.col(n).array() - mu) * (-log_std).exp()).square().sum();
    (*log_prob)(n) = -0.5 * quad - log_std.sum() - 0.5 * d * kLog2Pi;
  }
}

void DiagonalGaussian::logProbGradient(const Eigen::Ref<const Eigen::MatrixXd>& params,
                                       const Eigen::Ref<const Eigen::MatrixXd>& actions,
                                       Eigen::MatrixXd* gradient) const {
  checkActions(params, actions);
  const int d = dimension_;
  ensureSize(gradient, params.rows(), params.cols());
  for (Eigen::Index n = 0; n < params.cols(); ++n) {
    const auto mu = params.col(n).head(d).array();
    const auto inv_std = (-params.col(n).tail(d).array()).exp();
    const auto z = (actions.col(n).array() - mu) * inv_std;  // standardised action
    gradient->col(n).head(d).array() = z * inv_std;
    gradient->col(n).tail(d).array() = z.square() - 1.0;
  }
}

void DiagonalGaussian::entropy(const Eigen::Ref<const Eigen::MatrixXd>& params,
                               Eigen::VectorXd* entropy) const {
  checkParams(params, "entropy");
  const int d = dimension_;
  *entropy = params.bottomRows(d).colwise().sum().transpose();
  entropy->array() += 0.5 * d * (1.0 + kLog2Pi);
}

void DiagonalGaussian::kl(const Eigen::Ref<const Eigen::MatrixXd>& old_params,
                          const Eigen::Ref<const Eigen::MatrixXd>& new_params,
                          Eigen::VectorXd* kl) const {
  checkParams(old_params, "kl");
  checkSameShape(old_params, new_params, "DiagonalGaussian::kl");
  const int d = dimension_;
  kl->resize(old_params.cols());
  for (Eigen::Index n = 0; n < old_params.cols(); ++n) {
    const auto mu_o = old_params.col(n).head(d).array();
    const auto ls_o = old_params.col(n).tail(d).array();
    const auto mu_n = new_params.col(n).head(d).array();
    const auto ls_n = new_params.col(n).tail(d).array();
    const auto ratio = ((2.0 * ls_o).exp() + (mu_o - mu_n).square()) * (-2.0 * ls_n).exp();
    (*kl)(n) = (ls_n - ls_o + 0.5 * ratio - 0.5).sum();
  }
}

void DiagonalGaussian::klGradient(const Eigen::Ref<const Eigen::MatrixXd>& old_params,
                                  const Eigen::Ref<const Eigen::MatrixXd>& new_params,
                                  Eigen::MatrixXd* gradient) const {
  checkParams(old_params, "klGradient");
  checkSameShape(old_params, new_params, "DiagonalGaussian::klGradient");
  const int d = dimension_;
  ensureSize(gradient, old_params.rows(), old_params.cols());
  for (Eigen::Index n = 0; n < old_params.cols(); ++n) {
    const auto mu_o = old_params.col(n).head(d).array();
    const auto ls_o = old_params.col(n).tail(d).array();
    const auto mu_n = new_params.col(n).head(d).array();
    const auto inv_var_n = (-2.0 * new_params.col(n).tail(d).array()).exp();
    gradient->col(n).head(d).array() = (mu_n - mu_o) * inv_var_n;
    gradient->col(n).tail(d).array() =
        1.0 - ((2.0 * ls_o).exp() + (mu_o - mu_n).square()) * inv_var_n;
  }
}

namespace {

// M v per column: v_mu / sigma^2 and 2 v_log_sigma.
template <typename Scalar>
void gaussianFisherProduct(int d, const Eigen::Ref<const Eigen::Matrix<Scalar, -1, -1>>& params,
                           const Eigen::Ref<const Eigen::Matrix<Scalar, -1, -1>>& vectors,
                           Eigen::Matrix<Scalar, -1, -1>* out) {
  checkSameShape(params, vectors, "DiagonalGaussian::fisherProduct");
  ensureSize(out, params.rows(), params.cols());
  out->topRows(d).array() =
      vectors.topRows(d).array() * (Scalar(-2) * params.bottomRows(d).array()).exp();
  out->bottomRows(d) = Scalar(2) * vectors.bottomRows(d);
}

}  // namespace

void DiagonalGaussian::fisherProduct(const Eigen::Ref<const Eigen::MatrixXd>& params,
                                     const Eigen::Ref<const Eigen::MatrixXd>& vectors,
                                     Eigen::MatrixXd* out) const {
  checkParamRows(params.rows(), "fisherProduct");
  gaussianFisherProduct<double>(dimension_, params, vectors, out);
}

void DiagonalGaussian::fisherProduct(const Eigen::Ref<const Eigen::MatrixXf>& params,
                                     const Eigen::Ref<const Eigen::MatrixXf>& vectors,
                                     Eigen::MatrixXf* out) const {
  checkParamRows(params.rows(), "fisherProduct");
  gaussianFisherProduct<float>(dimension_, params, vectors, out);
}

Eigen::MatrixXd DiagonalGaussian::fisherMatrix(
    const Eigen::Ref<const Eigen::VectorXd>& params) const {
  checkParams(params, "fisherMatrix");
  const int d = dimension_;
  Eigen::VectorXd diagonal(2 * d);
  diagonal.head(d) = (-2.0 * params.tail(d).array()).exp();
  diagonal.tail(d).setConstant(2.0);
  return diagonal.asDiagonal();
}

void DiagonalGaussian::sample(const Eigen::Ref<const Eigen::VectorXd>& params,
                              const Eigen::Ref<const Eigen::VectorXd>& noise,
                              Eigen::Ref<Eigen::VectorXd> action) const {
  checkParams(params, "sample");
  const int d = dimension_;
  if (noise.size() != d || action.size() != d) {
    throw std::invalid_argument(
        "DiagonalGaussian::sample: noise and action need " + std::to_string(d) + " entries, got " +
        std::to_string(noise.size()) + " and " + std::to_string(action.size()));
  }
  action.array() = params.head(d).array() + params.tail(d).array().exp() * noise.array();
}

void DiagonalGaussian::mode(const Eigen::Ref<const Eigen::VectorXd>& params,
                            Eigen::Ref<Eigen::VectorXd> action) const {
  checkParams(params, "mode");
  if (action.size() != dimension_) {
    throw std::invalid_argument("DiagonalGaussian::mode: action needs " +
                                std::to_string(dimension_) + " entries, got " +
                                std::to_string(action.size()));
  }
  action = params.head(dimension_);
}

// ---------------------------------------------------------------- Categorical

Categorical::Categorical(int num_actions) : num_actions_(num_actions) {
  if (num_actions < 2) {
    throw std::invalid_argument("Categorical: needs at least 2 actions, got " +
                                std::to_string(num_actions));
  }
}

int Categorical::actionIndex(double action) const {
  const double rounded = std::round(action);
  if (!(rounded == action) || rounded < 0 || rounded >= num_actions_) {
    throw std::invalid_argument("Categorical: action " + std::to_string(action) +
                                " is not an index in [0, " + std::to_string(num_actions_) + ")");
  }
  return static_cast<int>(rounded);
}

void Categorical::logProb(const Eigen::Ref<const Eigen::MatrixXd>& params,
                          const Eigen::Ref<const Eigen::MatrixXd>& actions,
                          Eigen::VectorXd* log_prob) const {
  checkActions(params, actions);
  log_prob->resize(params.cols());
  for (Eigen::Index n = 0; n < params.cols(); ++n) {
    (*log_prob)(n) = params(actionIndex(actions(0, n)), n) - logSumExp(params.col(n));
  }
}

void Categorical::logProbGradient(const Eigen::Ref<const Eigen::MatrixXd>& params,
                                  const Eigen::Ref<const Eigen::MatrixXd>& actions,
                                  Eigen::MatrixXd* gradient) const {
  checkActions(params, actions);
  ensureSize(gradient, params.rows(), params.cols());
  for (Eigen::Index n = 0; n < params.cols(); ++n) {
    // d/dz (z_a - logsumexp z) = onehot(a) - softmax(z)
    gradient->col(n) = -(params.col(n).array() - logSumExp(params.col(n))).exp().matrix();
    (*gradient)(actionIndex(actions(0, n)), n) += 1.0;
  }
}

void Categorical::entropy(const Eigen::Ref<const Eigen::MatrixXd>& params,
                          Eigen::VectorXd* entropy) const {
  checkParams(params, "entropy");
  entropy->resize(params.cols());
  for (Eigen::Index n = 0; n < params.cols(); ++n) {
    const auto log_p = params.col(n).array() - logSumExp(params.col(n));
    (*entropy)(n) = -(log_p.exp() * log_p).sum();
  }
}

void Categorical::kl(const Eigen::Ref<const Eigen::MatrixXd>& old_params,
                     const Eigen::Ref<const Eigen::MatrixXd>& new_params,
                     Eigen::VectorXd* kl) const {
  checkParams(old_params, "kl");
  checkSameShape(old_params, new_params, "Categorical::kl");
  kl->resize(old_params.cols());
  for (Eigen::Index n = 0; n < old_params.cols(); ++n) {
    const auto log_p_old = old_params.col(n).array() - logSumExp(old_params.col(n));
    const auto log_p_new = new_params.col(n).array() - logSumExp(new_params.col(n));
    (*kl)(n) = (log_p_old.exp() * (log_p_old - log_p_new)).sum();
  }
}

void Categorical::klGradient(const Eigen::Ref<const Eigen::MatrixXd>& old_params,
                             const Eigen::Ref<const Eigen::MatrixXd>& new_params,
                             Eigen::MatrixXd* gradient) const {
  checkParams(old_params, "klGradient");
  checkSameShape(old_params, new_params, "Categorical::klGradient");
  ensureSize(gradient, old_params.rows(), old_params.cols());
  for (Eigen::Index n = 0; n < old_params.cols(); ++n) {
    // d/dz_new sum_k p_old,k (log p_old,k - log p_new,k) = p_new - p_old
    gradient->col(n) = (new_params.col(n).array() - logSumExp(new_params.col(n))).exp().matrix() -
                       (old_params.col(n).array() - logSumExp(old_params.col(n))).exp().matrix();
  }
}

namespace {

// (diag(p) - p p^T) v = p * (v - p.v) per column; p is built in the output column first.
template <typename Scalar>
void categoricalFisherProduct(const Eigen::Ref<const Eigen::Matrix<Scalar, -1, -1>>& params,
                              const Eigen::Ref<const Eigen::Matrix<Scalar, -1, -1>>& vectors,
                              Eigen::Matrix<Scalar, -1, -1>* out) {
  checkSameShape(params, vectors, "Categorical::fisherProduct");
  ensureSize(out, params.rows(), params.cols());
  for (Eigen::Index n = 0; n < params.cols(); ++n) {
    auto p = out->col(n);
    p = (params.col(n).array() - logSumExp(params.col(n))).exp().matrix();
    const Scalar p_dot_v = p.dot(vectors.col(n));
    p.array() *= vectors.col(n).array() - p_dot_v;
  }
}

}  // namespace

void Categorical::fisherProduct(const Eigen::Ref<const Eigen::MatrixXd>& params,
                                const Eigen::Ref<const Eigen::MatrixXd>& vectors,
                                Eigen::MatrixXd* out) const {
  checkParamRows(params.rows(), "fisherProduct");
  categoricalFisherProduct<double>(params, vectors, out);
}

void Categorical::fisherProduct(const Eigen::Ref<const Eigen::MatrixXf>& params,
                                const Eigen::Ref<const Eigen::MatrixXf>& vectors,
                                Eigen::MatrixXf* out) const {
  checkParamRows(params.rows(), "fisherProduct");
  categoricalFisherProduct<float>(params, vectors, out);
}

Eigen::MatrixXd Categorical::fisherMatrix(const Eigen::Ref<const Eigen::VectorXd>& params) const {
  checkParams(params, "fisherMatrix");
  const Eigen::VectorXd p = (params.array() - logSumExp(params)).exp().matrix();
  Eigen::MatrixXd m = -p * p.transpose();
  m.diagonal() += p;
  return m;
}

void Categorical::sample(const Eigen::Ref<const Eigen::VectorXd>& params,
                         const Eigen::Ref<const Eigen::VectorXd>& noise,
                         Eigen::Ref<Eigen::VectorXd> action) const {
  checkParams(params, "sample");
  if (noise.size() != 1 || action.size() != 1) {
    throw std::invalid_argument("Categorical::sample: noise and action need 1 entry, got " +
                                std::to_string(noise.size()) + " and " +
                                std::to_string(action.size()));
  }
  const double u = noise(0);
  if (!(u >= 0.0 && u < 1.0)) {
    throw std::invalid_argument("Categorical::sample: noise must be uniform in [0, 1), got " +
                                std::to_string(u));
  }
  const double lse = logSumExp(params);
  double cumulative = 0.0;
  int k = 0;
  // The last action takes any mass lost to rounding in the cumulative sum.
  for (; k + 1 < num_actions_; ++k) {
    cumulative += std::exp(params(k) - lse);
    if (u < cumulative) break;
  }
  action(0) = k;
}

void Categorical::mode(const Eigen::Ref<const Eigen::VectorXd>& params,
                       Eigen::Ref<Eigen::VectorXd> action) const {
  checkParams(params, "mode");
  if (action.size() != 1) {
    throw std::invalid_argument("Categorical::mode: action needs 1 entry, got " +
                                std::to_string(action.size()));
  }
  Eigen::Index k = 0;
  params.maxCoeff(&k);
  action(0) = static_cast<double>(k);
}

std::shared_ptr<const Distribution> makeDistribution(const std::string& name, int size) {
  if (name == "gaussian") return std::make_shared<DiagonalGaussian>(size);
  if (name == "categorical") return std::make_shared<Categorical>(size);
  throw std::invalid_argument("unknown distribution '" + name +
                              "' (expected \"gaussian\" or \"categorical\")");
}

}  // namespace trpo_ros
