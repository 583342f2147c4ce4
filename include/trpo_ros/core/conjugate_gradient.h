#pragma once
/// @file conjugate_gradient.h
/// Matrix-free conjugate gradient for A x = b with A symmetric positive definite,
/// A given only as a product v -> A v (paper, appendix C).

#include <functional>

#include <Eigen/Core>

namespace trpo_ros {

/// y = A v. `out` arrives sized like v; an operator that writes in place allocates nothing.
using LinearOperator =
    std::function<void(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd* out)>;

struct ConjugateGradientSettings {
  int max_iterations = 10;            ///< k, products with A at most (paper: 10)
  double residual_tolerance = 1e-10;  ///< stop once |r|^2 = |b - A x|^2 falls below this
};

struct ConjugateGradientResult {
  Eigen::VectorXd x;           ///< approximate solution, from x0 = 0
  int iterations = 0;          ///< products with A performed
  double residual_norm = 0.0;  ///< |r| of the recurrence, r = b - A x
  /// x^T A x = x^T (b - r), a by-product of the recurrence (the s^T A s of the TRPO
  /// step size, appendix C) that saves one more product with A.
  double x_dot_ax = 0.0;
  /// false when a search direction met p^T A p <= 0 or a non-finite number: A is not
  /// positive definite along it. The iteration then stops with the x reached so far.
  bool positive_definite = true;
};

/// Hestenes-Stiefel CG from x0 = 0:
///   r = p = b; repeat: alpha = r.r / p.Ap; x += alpha p; r -= alpha Ap;
///                      p = r + (r'.r' / r.r) p
/// The loop allocates nothing beyond what `apply` does; three work vectors of b's size
/// are allocated once per call. @throws std::invalid_argument if max_iterations < 0.
void conjugateGradient(const LinearOperator& apply, const Eigen::Ref<const Eigen::VectorXd>& b,
                       const ConjugateGradientSettings& settings, ConjugateGradientResult* result);

}  // namespace trpo_ros
