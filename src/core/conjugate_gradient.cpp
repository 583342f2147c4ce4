#include "trpo_ros/core/conjugate_gradient.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace trpo_ros {

void conjugateGradient(const LinearOperator& apply, const Eigen::Ref<const Eigen::VectorXd>& b,
                       const ConjugateGradientSettings& settings, ConjugateGradientResult* result) {
  if (settings.max_iterations < 0) {
    throw std::invalid_argument("conjugateGradient: max_iterations must be >= 0, got " +
                                std::to_string(settings.max_iterations));
  }
  const Eigen::Index n = b.size();
  result->x.setZero(n);
  result->iterations = 0;
  result->positive_definite = true;
  Eigen::VectorXd r = b;
  Eigen::VectorXd p = b;
  Eigen::VectorXd ap(n);
  double r_dot_r = r.squaredNorm();
  while (result->iterations < settings.max_iterations && r_dot_r >= settings.residual_tolerance) {
    apply(p, &ap);
    ++result->iterations;
    const double p_ap = p.dot(ap);
    if (!(p_ap > 0.0) || !std::isfinite(p_ap)) {
      result->positive_definite = false;
      break;
    }
    const double alpha = r_dot_r / p_ap;
    result->x.noalias() += alpha * p;
    r.noalias() -= alpha * ap;
    const double next = r.squaredNorm();
    p = r + (next / r_dot_r) * p;
    r_dot_r = next;
  }
  result->residual_norm = std::sqrt(r_dot_r);
  result->x_dot_ax = result->x.dot(b - r);
}

}  // namespace trpo_ros
