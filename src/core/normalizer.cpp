#include "trpo_ros/core/normalizer.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace trpo_ros {

namespace {
// Keeps a constant dimension (std 0) finite: it normalises to 0, not to inf.
constexpr double kStdEpsilon = 1e-8;
}  // namespace

ObservationNormalizer::ObservationNormalizer(int size, double clip) : clip_(clip) {
  if (size < 1) {
    throw std::invalid_argument("ObservationNormalizer: size must be positive, got " +
                                std::to_string(size));
  }
  if (!(clip > 0.0)) {
    throw std::invalid_argument("ObservationNormalizer: clip must be positive, got " +
                                std::to_string(clip));
  }
  mean_.setZero(size);
  m2_.setZero(size);
  std_.setOnes(size);
  refreshScale();
}

void ObservationNormalizer::refreshStd() {
  if (count_ == 0.0) {
    std_.setOnes();  // no data: the identity
  } else {
    std_ = (m2_ / count_).cwiseSqrt();
  }
  refreshScale();
}

void ObservationNormalizer::refreshScale() {
  inv_scale_ = (std_.array() + kStdEpsilon).inverse().matrix();
}

void ObservationNormalizer::update(const Eigen::Ref<const Eigen::MatrixXd>& batch) {
  if (batch.rows() != size()) {
    throw std::invalid_argument("ObservationNormalizer::update: batch has " +
                                std::to_string(batch.rows()) + " rows, expected " +
                                std::to_string(size()));
  }
  if (batch.cols() == 0) return;
  if (!batch.allFinite()) {
    throw std::invalid_argument("ObservationNormalizer::update: batch has a non-finite entry");
  }
  const double n_b = static_cast<double>(batch.cols());
  const Eigen::VectorXd mean_b = batch.rowwise().mean();
  const Eigen::VectorXd m2_b = (batch.colwise() - mean_b).rowwise().squaredNorm();
  const double n = count_ + n_b;
  const Eigen::VectorXd delta = mean_b - mean_;
  mean_ += delta * (n_b / n);
  m2_ += m2_b + delta.cwiseAbs2() * (count_ * n_b / n);
  count_ = n;
  refreshStd();
}

void ObservationNormalizer::normalize(const Eigen::Ref<const Eigen::VectorXd>& raw,
                                      Eigen::VectorXd* out) const {
  if (raw.size() != size()) {
    throw std::invalid_argument("ObservationNormalizer::normalize: observation has " +
                                std::to_string(raw.size()) + " entries, expected " +
                                std::to_string(size()));
  }
  if (out->size() != size()) out->resize(size());
  out->array() = ((raw - mean_).array() * inv_scale_.array()).max(-clip_).min(clip_);
}

void ObservationNormalizer::normalizeBatch(const Eigen::Ref<const Eigen::MatrixXd>& raw,
                                           Eigen::MatrixXd* out) const {
  if (raw.rows() != size()) {
    throw std::invalid_argument("ObservationNormalizer::normalizeBatch: batch has " +
                                std::to_string(raw.rows()) + " rows, expected " +
                                std::to_string(size()));
  }
  out->resize(raw.rows(), raw.cols());
  out->array() =
      ((raw.colwise() - mean_).array().colwise() * inv_scale_.array()).max(-clip_).min(clip_);
}

NormalizerState ObservationNormalizer::state() const {
  NormalizerState state;
  state.mean = mean_;
  state.std = std_;
  state.count = count_;
  state.clip = clip_;
  return state;
}

void ObservationNormalizer::setState(const NormalizerState& state) {
  if (state.mean.size() != size() || state.std.size() != size()) {
    throw std::invalid_argument("ObservationNormalizer::setState: mean and std need " +
                                std::to_string(size()) + " entries, got " +
                                std::to_string(state.mean.size()) + " and " +
                                std::to_string(state.std.size()));
  }
  if (!state.mean.allFinite() || !state.std.allFinite() || (state.std.array() < 0.0).any()) {
    throw std::invalid_argument(
        "ObservationNormalizer::setState: mean and std must be finite, "
        "std non-negative");
  }
  if (!(state.count >= 0.0) || !(state.clip > 0.0)) {
    throw std::invalid_argument("ObservationNormalizer::setState: count must be >= 0 and clip > 0");
  }
  mean_ = state.mean;
  std_ = state.std;
  count_ = state.count;
  clip_ = state.clip;
  m2_ = std_.cwiseAbs2() * count_;
  refreshScale();
}

void ObservationNormalizer::setMoments(double count, const Eigen::Ref<const Eigen::VectorXd>& mean,
                                       const Eigen::Ref<const Eigen::VectorXd>& m2) {
  if (mean.size() != size() || m2.size() != size()) {
    throw std::invalid_argument("ObservationNormalizer::setMoments: mean and m2 need " +
                                std::to_string(size()) + " entries, got " +
                                std::to_string(mean.size()) + " and " +
                                std::to_string(m2.size()));
  }
  if (!std::isfinite(count) || count < 0.0) {
    throw std::invalid_argument(
        "ObservationNormalizer::setMoments: count must be finite and >= 0, got " +
        std::to_string(count));
  }
  if (!mean.allFinite() || !m2.allFinite() || (m2.array() < 0.0).any()) {
    throw std::invalid_argument(
        "ObservationNormalizer::setMoments: mean and m2 must be finite, m2 non-negative");
  }
  if (count == 0.0 && ((mean.array() != 0.0).any() || (m2.array() != 0.0).any())) {
    throw std::invalid_argument(
        "ObservationNormalizer::setMoments: count 0 (no data) needs zero mean and m2");
  }
  mean_ = mean;
  m2_ = m2;
  count_ = count;
  refreshStd();
}

}  // namespace trpo_ros
