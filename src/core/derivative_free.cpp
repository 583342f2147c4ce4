#include "trpo_ros/core/derivative_free.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace trpo_ros {

namespace {

void checkInitialMean(const char* who, const Eigen::Ref<const Eigen::VectorXd>& mean) {
  if (mean.size() < 1) throw std::invalid_argument(std::string(who) + ": initial mean is empty");
  if (!mean.allFinite())
    throw std::invalid_argument(std::string(who) + ": initial mean has a non-finite entry");
}

// The checks tell() makes before touching anything, so a rejected call changes nothing.
void checkScores(const char* who, bool sampled, Eigen::Index expected,
                 const Eigen::Ref<const Eigen::VectorXd>& scores) {
  if (!sampled)
    throw std::invalid_argument(std::string(who) +
                                ": tell() before ask() in this generation (no candidates)");
  if (scores.size() != expected)
    throw std::invalid_argument(std::string(who) + ": expected " + std::to_string(expected) +
                                " scores (one per candidate), got " +
                                std::to_string(scores.size()));
  for (Eigen::Index k = 0; k < scores.size(); ++k) {
    if (!std::isfinite(scores(k)))
      throw std::invalid_argument(std::string(who) + ": score " + std::to_string(k) +
                                  " is not finite");
  }
}

// Puts the indices of the `count` highest scores first, best first; ties go to the lower
// column index. No allocation (order is sized once).
void rankBest(const Eigen::Ref<const Eigen::VectorXd>& scores, int count,
              std::vector<int>* order) {
  std::iota(order->begin(), order->end(), 0);
  std::partial_sort(order->begin(), order->begin() + count, order->end(), [&scores](int a, int b) {
    return scores(a) > scores(b) || (scores(a) == scores(b) && a < b);
  });
}

}  // namespace

// ---------------------------------------------------------------------------------------
// CrossEntropyMethod

CrossEntropyMethod::CrossEntropyMethod(const Eigen::Ref<const Eigen::VectorXd>& initial_mean,
                                       const CemSettings& settings, std::uint64_t seed)
    : settings_(settings), normal_(seed) {
  checkInitialMean("CrossEntropyMethod", initial_mean);
  if (settings.population < 1)
    throw std::invalid_argument("CrossEntropyMethod: population must be >= 1, got " +
                                std::to_string(settings.population));
  if (!(settings.elite_fraction > 0.0 && settings.elite_fraction <= 1.0))
    throw std::invalid_argument("CrossEntropyMethod: elite_fraction must be in (0, 1], got " +
                                std::to_string(settings.elite_fraction));
  if (!(settings.initial_std > 0.0 && std::isfinite(settings.initial_std)))
    throw std::invalid_argument(
        "CrossEntropyMethod: initial_std must be positive and finite, got " +
        std::to_string(settings.initial_std));
  if (!(settings.extra_std >= 0.0 && std::isfinite(settings.extra_std)))
    throw std::invalid_argument("CrossEntropyMethod: extra_std must be >= 0 and finite, got " +
                                std::to_string(settings.extra_std));
  if (settings.extra_std_generations < 0 ||
      (settings.extra_std > 0.0 && settings.extra_std_generations < 1))
    throw std::invalid_argument(
        "CrossEntropyMethod: extra_std_generations must be >= 1 when extra_std > 0 (and never "
        "negative), got " +
        std::to_string(settings.extra_std_generations));
  elite_count_ = std::max(
      1, static_cast<int>(std::lround(settings.elite_fraction * settings.population)));
  const Eigen::Index n = initial_mean.size();
  mean_ = initial_mean;
  std_ = Eigen::VectorXd::Constant(n, settings.initial_std);
  sample_std_.resize(n);
  candidates_.resize(n, settings.population);
  order_.resize(settings.population);
}

double CrossEntropyMethod::extraVariance() const {
  if (settings_.extra_std_generations < 1) return 0.0;
  const double remaining =
      1.0 - static_cast<double>(generation_) / settings_.extra_std_generations;
  return settings_.extra_std * settings_.extra_std * std::max(0.0, remaining);
}

const Eigen::MatrixXd& CrossEntropyMethod::ask() {
  if (!sampled_) {
    normal_.fill(candidates_);
    sample_std_ = (std_.array().square() + extraVariance()).sqrt();
    candidates_ = (sample_std_.asDiagonal() * candidates_).colwise() + mean_;
    sampled_ = true;
  }
  return candidates_;
}

void CrossEntropyMethod::tell(const Eigen::Ref<const Eigen::VectorXd>& scores) {
  checkScores("CrossEntropyMethod", sampled_, settings_.population, scores);
  rankBest(scores, elite_count_, &order_);
  mean_.setZero();
  for (int i = 0; i < elite_count_; ++i) mean_ += candidates_.col(order_[i]);
  mean_ /= elite_count_;
  std_.setZero();
  for (int i = 0; i < elite_count_; ++i)
    std_.array() += (candidates_.col(order_[i]) - mean_).array().square();
  std_ = (std_ / elite_count_).cwiseSqrt();
  sampled_ = false;
  ++generation_;
}

// ---------------------------------------------------------------------------------------
// CmaEs

CmaEs::CmaEs(const Eigen::Ref<const Eigen::VectorXd>& initial_mean, const CmaEsSettings& settings,
             std::uint64_t seed)
    : normal_(seed) {
  checkInitialMean("CmaEs", initial_mean);
  if (settings.population == 1 || settings.population < 0)
    throw std::invalid_argument("CmaEs: population must be >= 2 (or 0 for the default), got " +
                                std::to_string(settings.population));
  if (!(settings.initial_sigma > 0.0 && std::isfinite(settings.initial_sigma)))
    throw std::invalid_argument("CmaEs: initial_sigma must be positive and finite, got " +
                                std::to_string(settings.initial_sigma));
  const Eigen::Index n_index = initial_mean.size();
  const double n = static_cast<double>(n_index);
  lambda_ = settings.population > 0 ? settings.population
                                    : 4 + static_cast<int>(std::floor(3.0 * std::log(n)));
  mu_ = lambda_ / 2;
  weights_.resize(mu_);
  for (int i = 0; i < mu_; ++i) weights_(i) = std::log((lambda_ + 1) / 2.0) - std::log(i + 1.0);
  weights_ /= weights_.sum();
  mu_eff_ = 1.0 / weights_.squaredNorm();

  c_sigma_ = (mu_eff_ + 2.0) / (n + mu_eff_ + 5.0);
  d_sigma_ = 1.0 + 2.0 * std::max(0.0, std::sqrt((mu_eff_ - 1.0) / (n + 1.0)) - 1.0) + c_sigma_;
  c_c_ = (4.0 + mu_eff_ / n) / (n + 4.0 + 2.0 * mu_eff_ / n);
  c_1_ = 2.0 / ((n + 1.3) * (n + 1.3) + mu_eff_);
  c_mu_ = std::min(1.0 - c_1_,
                   2.0 * (mu_eff_ - 2.0 + 1.0 / mu_eff_) / ((n + 2.0) * (n + 2.0) + mu_eff_));
  chi_n_ = std::sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));
  eigen_interval_ = 1.0 / (10.0 * n * (c_1_ + c_mu_));

  mean_ = initial_mean;
  sigma_ = settings.initial_sigma;
  p_sigma_ = Eigen::VectorXd::Zero(n_index);
  p_c_ = Eigen::VectorXd::Zero(n_index);
  c_ = Eigen::MatrixXd::Identity(n_index, n_index);
  b_ = Eigen::MatrixXd::Identity(n_index, n_index);
  d_ = Eigen::VectorXd::Ones(n_index);
  // Sizes the solver's buffers now. Not by assigning SelfAdjointEigenSolver(n): that
  // constructor leaves its info field uninitialised and the assignment reads it (UB,
  // found by the sanitized experiment_test).
  eigen_solver_.compute(c_);
  z_.resize(n_index, lambda_);
  y_.resize(n_index, lambda_);
  candidates_.resize(n_index, lambda_);
  selected_.resize(n_index, mu_);
  y_w_.resize(n_index);
  z_w_.resize(n_index);
  work_.resize(n_index);
  order_.resize(lambda_);
}

Eigen::MatrixXd CmaEs::covariance() const { return c_.selfadjointView<Eigen::Lower>(); }

const Eigen::MatrixXd& CmaEs::ask() {
  if (!sampled_) {
    normal_.fill(z_);
    candidates_.noalias() = d_.asDiagonal() * z_;  // D z, staged in candidates_
    y_.noalias() = b_ * candidates_;
    candidates_ = (sigma_ * y_).colwise() + mean_;
    sampled_ = true;
  }
  return candidates_;
}

void CmaEs::tell(const Eigen::Ref<const Eigen::VectorXd>& scores) {
  checkScores("CmaEs", sampled_, lambda_, scores);
  rankBest(scores, mu_, &order_);
  y_w_.setZero();
  z_w_.setZero();
  for (int i = 0; i < mu_; ++i) {
    y_w_ += weights_(i) * y_.col(order_[i]);
    z_w_ += weights_(i) * z_.col(order_[i]);
    selected_.col(i) = std::sqrt(weights_(i)) * y_.col(order_[i]);
  }
  mean_ += sigma_ * y_w_;

  // Cumulation: B <z>_w = C^{-1/2} <y>_w with the B, D that drew this generation.
  work_.noalias() = b_ * z_w_;
  p_sigma_ = (1.0 - c_sigma_) * p_sigma_ + std::sqrt(c_sigma_ * (2.0 - c_sigma_) * mu_eff_) * work_;
  const double p_sigma_norm = p_sigma_.norm();
  const double n = static_cast<double>(mean_.size());
  const bool h_sigma =
      p_sigma_norm / std::sqrt(1.0 - std::pow(1.0 - c_sigma_, 2.0 * (generation_ + 1))) <
      (1.4 + 2.0 / (n + 1.0)) * chi_n_;
  p_c_ *= 1.0 - c_c_;
  if (h_sigma) p_c_ += std::sqrt(c_c_ * (2.0 - c_c_) * mu_eff_) * y_w_;

  // Rank-one and rank-mu updates on the lower triangle.
  const double stall = h_sigma ? 0.0 : c_1_ * c_c_ * (2.0 - c_c_);
  c_.triangularView<Eigen::Lower>() *= 1.0 - c_1_ - c_mu_ + stall;
  c_.selfadjointView<Eigen::Lower>().rankUpdate(p_c_, c_1_);
  c_.selfadjointView<Eigen::Lower>().rankUpdate(selected_, c_mu_);

  sigma_ *= std::exp((c_sigma_ / d_sigma_) * (p_sigma_norm / chi_n_ - 1.0));

  sampled_ = false;
  ++generation_;
  if (generation_ - eigen_generation_ >= eigen_interval_) decompose();
}

void CmaEs::decompose() {
  eigen_solver_.compute(c_);  // reads the lower triangle only
  b_ = eigen_solver_.eigenvectors();
  // Round-off can make a tiny eigenvalue negative; it then draws no variance.
  d_ = eigen_solver_.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  eigen_generation_ = generation_;
  ++eigendecompositions_;
}

}  // namespace trpo_ros
