#pragma once
/// @file derivative_free.h
/// The paper's derivative-free baselines (section 8.1, Figure 4): the cross-entropy
/// method and CMA-ES, as ask/tell optimisers that maximise a black-box score of a
/// parameter vector theta (n = theta's size), e.g. the return of the policy theta.
///
/// Both are score-based, in fact rank-based: tell() only uses the order of the scores,
/// so any increasing transform of the return gives the same search. Ties are broken by
/// column index, which keeps a run deterministic given its seed. Per generation:
///   X = ask()         n x lambda candidates, one per column, drawn from the search
///                     distribution (the same matrix until the next tell);
///   tell(scores)      lambda scores in column order, higher is better; the
///                     distribution is refit from the best candidates.
/// mean() is the search mean, the single parameter vector to report as "the policy".
///
/// Cross-entropy method (Rubinstein; "noisy CEM" of Szita & Lorincz 2006), a diagonal
/// Gaussian N(m, diag(s^2 + e_t)) with e_t the noise variance of generation t:
///   x_k = m + sqrt(s^2 + e_t) .* z_k,  z_k ~ N(0, I),  k = 1..N  (N = population)
///   E = the K = max(1, round(rho N)) best x_k            (rho = elite_fraction)
///   m <- mean of E;  s^2 <- (1/K) sum_{x in E} (x - m)^2 per coordinate (the maximum-
///   likelihood refit, biased variance)
///   e_t = extra_std^2 max(0, 1 - t / T)                  (T = extra_std_generations)
/// "Noisy" is e_t: extra variance keeps the search from collapsing onto a premature
/// elite before the scores have separated (plain CEM: extra_std = 0). As in Szita &
/// Lorincz (Z_t = max(5 - t/10, 0), added to the variance) and in rllab's cem.py, the
/// ADDED VARIANCE decreases linearly to 0 over T generations, i.e. the added standard
/// deviation is extra_std sqrt(max(0, 1 - t/T)); it applies from generation 0.
/// Defaults are this project's choice: population 100, elite fraction 0.2, initial std
/// 1, no extra noise unless asked (Szita & Lorincz's Tetris runs: N = 100, rho = 0.1).
///
/// CMA-ES (Hansen & Ostermeier 1996): the standard (mu/mu_w, lambda)-CMA-ES of Hansen's
/// tutorial ("The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772, Table 1 defaults
/// and the summary in appendix A), positive recombination weights only, c_m = 1:
///   lambda = 4 + floor(3 ln n), mu = floor(lambda / 2)
///   w_i = (ln((lambda + 1) / 2) - ln i) / sum_j (...),  i = 1..mu;  mu_eff = 1 / sum w_i^2
///   c_sigma = (mu_eff + 2) / (n + mu_eff + 5)
///   d_sigma = 1 + 2 max(0, sqrt((mu_eff - 1) / (n + 1)) - 1) + c_sigma
///   c_c = (4 + mu_eff / n) / (n + 4 + 2 mu_eff / n)
///   c_1 = 2 / ((n + 1.3)^2 + mu_eff)
///   c_mu = min(1 - c_1, 2 (mu_eff - 2 + 1 / mu_eff) / ((n + 2)^2 + mu_eff))
///   sampling: z_k ~ N(0, I), y_k = B D z_k (C = B D^2 B^T), x_k = m + sigma y_k
///   with x_{i:lambda} the i-th best: <y>_w = sum_i w_i y_{i:lambda}, <z>_w likewise
///   m <- m + sigma <y>_w
///   p_sigma <- (1 - c_sigma) p_sigma + sqrt(c_sigma (2 - c_sigma) mu_eff) B <z>_w
///              (B <z>_w = C^{-1/2} <y>_w)
///   h_sigma = [|p_sigma| / sqrt(1 - (1 - c_sigma)^(2 (g + 1))) < (1.4 + 2 / (n + 1)) E|N(0,I)|]
///             (g = generation(), the tells before this one)
///   p_c <- (1 - c_c) p_c + h_sigma sqrt(c_c (2 - c_c) mu_eff) <y>_w
///   C <- (1 - c_1 - c_mu + (1 - h_sigma) c_1 c_c (2 - c_c)) C
///        + c_1 p_c p_c^T                                   (rank-one update)
///        + c_mu sum_i w_i y_{i:lambda} y_{i:lambda}^T      (rank-mu update)
///   sigma <- sigma exp((c_sigma / d_sigma) (|p_sigma| / E|N(0,I)| - 1))   (step-size control)
///   E|N(0,I)| ~ sqrt(n) (1 - 1 / (4 n) + 1 / (21 n^2)).
/// Lazy eigendecomposition, as in the tutorial's code (purecmaes): B and D are
/// recomputed only once lambda / (c_1 + c_mu) / n / 10 function evaluations have passed
/// since the last one, i.e. every 1 / (10 n (c_1 + c_mu)) generations (every generation
/// for n = 10; about every 10 generations for n = 1200). This keeps the cost per
/// evaluation O(n^2): a generation costs O(n^2 lambda), never an O(n^3) per candidate.
/// C is stored as its lower triangle. Once constructed, ask() and tell() allocate nothing,
/// except inside an eigendecomposition and Eigen's blocking buffer for the n x n by
/// n x lambda product of ask() at large n (one buffer per generation at n = 1200).

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "trpo_ros/core/normal_source.h"

namespace trpo_ros {

struct CemSettings {
  int population = 100;           ///< N, candidates per generation (>= 1)
  double elite_fraction = 0.2;    ///< rho in (0, 1]: the best max(1, round(rho N)) are refit
  double initial_std = 1.0;       ///< s of the first generation, per coordinate (> 0)
  double extra_std = 0.0;         ///< noisy CEM: sqrt of the variance added in generation 0 (>= 0)
  int extra_std_generations = 0;  ///< T: the added variance decreases linearly to 0 over T
                                  ///< generations (>= 1 when extra_std > 0)
};

/// Cross-entropy method with a diagonal Gaussian search distribution (formulas in the
/// file comment). ask() and tell() allocate nothing once constructed. Not thread-safe.
class CrossEntropyMethod {
 public:
  /// @param initial_mean m of the first generation, n >= 1 finite entries.
  /// @throws std::invalid_argument on an empty or non-finite mean or a setting outside
  ///         the ranges documented in CemSettings.
  CrossEntropyMethod(const Eigen::Ref<const Eigen::VectorXd>& initial_mean,
                     const CemSettings& settings, std::uint64_t seed);

  /// This generation's candidates, n x population, one per column. Drawn on the first
  /// call after construction or tell(); later calls return the same matrix.
  const Eigen::MatrixXd& ask();
  /// Refits mean and std from the elite of the candidates of ask().
  /// @param scores population entries in column order, higher is better.
  /// @throws std::invalid_argument (object unchanged) before ask() in this generation,
  ///         on a size mismatch or a non-finite score.
  void tell(const Eigen::Ref<const Eigen::VectorXd>& scores);

  /// Current search mean m (n): the parameter vector to report.
  const Eigen::VectorXd& mean() const { return mean_; }
  /// Current refit standard deviation s (n), without the extra noise; initial_std before
  /// the first tell.
  const Eigen::VectorXd& stddev() const { return std_; }
  /// e_t, the variance added to every coordinate when sampling generation t = generation().
  double extraVariance() const;
  /// K = max(1, round(elite_fraction population)).
  int eliteCount() const { return elite_count_; }
  int population() const { return settings_.population; }
  int dimension() const { return static_cast<int>(mean_.size()); }
  /// Number of tell() calls so far.
  int generation() const { return generation_; }

 private:
  CemSettings settings_;
  int elite_count_;
  NormalSource normal_;
  Eigen::VectorXd mean_;
  Eigen::VectorXd std_;
  Eigen::VectorXd sample_std_;   ///< sqrt(s^2 + e_t), workspace
  Eigen::MatrixXd candidates_;   ///< n x N
  std::vector<int> order_;       ///< candidate indices, best first after tell
  bool sampled_ = false;         ///< candidates_ belong to this generation
  int generation_ = 0;
};

struct CmaEsSettings {
  int population = 0;          ///< lambda (>= 2); 0 = 4 + floor(3 ln n) (tutorial, Table 1)
  double initial_sigma = 0.5;  ///< sigma of the first generation (> 0), in units of theta
};

/// (mu/mu_w, lambda)-CMA-ES (formulas in the file comment). Memory O(n^2): three n x n
/// matrices (C, B, the eigensolver's copy). Not thread-safe.
class CmaEs {
 public:
  /// @param initial_mean m of the first generation, n >= 1 finite entries; C starts at I.
  /// @throws std::invalid_argument on an empty or non-finite mean, population 1 or < 0,
  ///         or initial_sigma <= 0 or non-finite.
  CmaEs(const Eigen::Ref<const Eigen::VectorXd>& initial_mean, const CmaEsSettings& settings,
        std::uint64_t seed);

  /// This generation's candidates, n x lambda, one per column. Drawn on the first call
  /// after construction or tell(); later calls return the same matrix.
  const Eigen::MatrixXd& ask();
  /// Updates mean, evolution paths, C and sigma from the ranking of the candidates.
  /// @param scores lambda entries in column order, higher is better.
  /// @throws std::invalid_argument (object unchanged) before ask() in this generation,
  ///         on a size mismatch or a non-finite score.
  void tell(const Eigen::Ref<const Eigen::VectorXd>& scores);

  /// Current search mean m (n): the parameter vector to report.
  const Eigen::VectorXd& mean() const { return mean_; }
  /// Current step size sigma.
  double sigma() const { return sigma_; }
  /// Current covariance matrix C (n x n, symmetric; allocates a copy).
  Eigen::MatrixXd covariance() const;
  /// lambda, candidates per generation.
  int population() const { return lambda_; }
  /// mu = floor(lambda / 2), the candidates recombined.
  int parents() const { return mu_; }
  /// mu_eff = 1 / sum w_i^2.
  double effectiveParents() const { return mu_eff_; }
  int dimension() const { return static_cast<int>(mean_.size()); }
  /// Number of tell() calls so far.
  int generation() const { return generation_; }
  /// Eigendecompositions of C performed so far (the lazy schedule in the file comment).
  int eigendecompositions() const { return eigendecompositions_; }

 private:
  void decompose();  ///< B, D from C

  int lambda_;
  int mu_;
  Eigen::VectorXd weights_;  ///< w_1..w_mu, sum 1
  double mu_eff_;
  double c_sigma_, d_sigma_, c_c_, c_1_, c_mu_, chi_n_;
  double eigen_interval_;  ///< generations between eigendecompositions
  NormalSource normal_;

  Eigen::VectorXd mean_;
  double sigma_;
  Eigen::VectorXd p_sigma_, p_c_;
  Eigen::MatrixXd c_;  ///< covariance, lower triangle valid
  Eigen::MatrixXd b_;  ///< eigenvectors of C, one per column
  Eigen::VectorXd d_;  ///< square roots of C's eigenvalues
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen_solver_;

  Eigen::MatrixXd z_;           ///< n x lambda standard normal draws
  Eigen::MatrixXd y_;           ///< n x lambda, B D z
  Eigen::MatrixXd candidates_;  ///< n x lambda, m + sigma y
  Eigen::MatrixXd selected_;    ///< n x mu, sqrt(w_i) y_{i:lambda} for the rank-mu update
  Eigen::VectorXd y_w_, z_w_, work_;
  std::vector<int> order_;
  bool sampled_ = false;
  int generation_ = 0;
  int eigen_generation_ = 0;  ///< generation of the last eigendecomposition
  int eigendecompositions_ = 0;
};

}  // namespace trpo_ros
