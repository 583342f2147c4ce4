#pragma once
/// @file normalizer.h
/// Running mean and standard deviation of observations (modular_rl's ZFilter,
/// baselines' RunningMeanStd): normalized = clip((raw - mean) / (std + 1e-8), -clip, clip).

#include <Eigen/Core>

namespace trpo_ros {

/// What a policy file stores of a normaliser: enough to normalise exactly as it did.
/// Continuing its running statistics bit for bit needs the moments instead (m2(),
/// setMoments()), as trainer checkpoints do.
struct NormalizerState {
  Eigen::VectorXd mean;  ///< per observation dimension
  Eigen::VectorXd std;   ///< population standard deviation per dimension (>= 0)
  double count = 0.0;    ///< observations merged so far (0: identity transform)
  double clip = 5.0;     ///< bound on |normalized| per dimension
};

/// Observation normaliser. Before any data (count 0) it is the identity, clipped.
class ObservationNormalizer {
 public:
  /// @throws std::invalid_argument if size < 1 or clip <= 0.
  explicit ObservationNormalizer(int size, double clip = 5.0);

  int size() const { return static_cast<int>(mean_.size()); }
  double count() const { return count_; }
  double clip() const { return clip_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  /// Population standard deviation; ones before any data (unless set by setState).
  const Eigen::VectorXd& stddev() const { return std_; }
  /// Sum of squared deviations from the mean per dimension (M2 = count stddev^2); exact
  /// after update() and setMoments(), rounded from std after setState().
  const Eigen::VectorXd& m2() const { return m2_; }

  /// Merges a batch (size() x N) into the running statistics with the parallel
  /// Welford update (Chan et al.): with delta = mean_b - mean_a, n = n_a + n_b,
  /// mean = mean_a + delta n_b / n, M2 = M2_a + M2_b + delta^2 n_a n_b / n.
  /// @throws std::invalid_argument on a size mismatch or a non-finite entry.
  void update(const Eigen::Ref<const Eigen::MatrixXd>& batch);

  /// One raw observation to its normalised form; out: size(), resized (no allocation
  /// once sized). `out` may not alias `raw`.
  void normalize(const Eigen::Ref<const Eigen::VectorXd>& raw, Eigen::VectorXd* out) const;
  /// A batch (size() x N), column by column; out resized.
  void normalizeBatch(const Eigen::Ref<const Eigen::MatrixXd>& raw, Eigen::MatrixXd* out) const;

  NormalizerState state() const;
  /// Sets mean, std, count and clip; M2 becomes count std^2 (rounded, see setMoments).
  /// @throws std::invalid_argument on a size mismatch, negative std or count, clip <= 0.
  void setState(const NormalizerState& state);

  /// Restores the running moments exactly, as read from count(), mean() and m2(): later
  /// update() calls give the same bits as on the normaliser they were read from. std
  /// becomes sqrt(m2 / count); count 0 (no data) needs zero mean and m2 and gives the
  /// initial identity. clip() is kept.
  /// @throws std::invalid_argument on a size mismatch, a non-finite entry, a negative
  ///         count or m2 entry, or count 0 with a nonzero mean or m2.
  void setMoments(double count, const Eigen::Ref<const Eigen::VectorXd>& mean,
                  const Eigen::Ref<const Eigen::VectorXd>& m2);

 private:
  void refreshStd();    ///< std_ = sqrt(m2_ / count_) (ones for count 0), then refreshScale()
  void refreshScale();  ///< inv_scale_ from std_

  Eigen::VectorXd mean_;
  Eigen::VectorXd m2_;         ///< sum of squared deviations from the mean
  Eigen::VectorXd std_;        ///< sqrt(m2 / count), or as set by setState
  Eigen::VectorXd inv_scale_;  ///< cached 1 / (std + 1e-8)
  double count_ = 0.0;
  double clip_;
};

}  // namespace trpo_ros
