// The Environment's reward terms (task.h RewardTerm) and the contact forces the terms
// and the observation read.
#include <mujoco/mujoco.h>

#include <algorithm>

#include "trpo_ros/sim/environment.h"

namespace trpo_ros {

void Environment::startRewardTerms() {
  for (std::size_t t = 0; t < task_.reward_terms.size(); ++t) {
    const RewardTerm& term = task_.reward_terms[t];
    if (term.kind != RewardKind::kForwardVelocity) continue;
    term_before_[t] = term.joint.empty() ? data_->xpos[3 * term_source_[t] + term.axis]
                                         : data_->qpos[term_source_[t]];
  }
}

double Environment::rewardOfStep(double control_cost, double impact, bool unhealthy) {
  const std::size_t terms = task_.reward_terms.size();
  for (std::size_t t = 0; t < terms; ++t) {
    const RewardTerm& term = task_.reward_terms[t];
    switch (term.kind) {
      case RewardKind::kForwardVelocity: {
        const double after = term.joint.empty() ? data_->xpos[3 * term_source_[t] + term.axis]
                                                : data_->qpos[term_source_[t]];
        term_values_[t] = (after - term_before_[t]) / dt_;
        break;
      }
      case RewardKind::kControlCost:
        term_values_[t] = control_cost;
        break;
      case RewardKind::kAliveBonus:
        term_values_[t] = 1.0;
        break;
      case RewardKind::kContactCost: {
        double cost = 0.0;
        double force[3];
        for (const int b : term_ids_[t]) {
          contactForces(&b, 1, force);
          for (const double f : force) {
            const double clipped = std::clamp(f, -term.clip, term.clip);
            cost += clipped * clipped;
          }
        }
        term_values_[t] = cost;
        break;
      }
      case RewardKind::kFootImpact:
        term_values_[t] = impact;
        break;
    }
  }
  return task_.reward(term_values_.data(), unhealthy);
}

double Environment::impactNow() const {
  mjtNum force[6];
  double penalty = 0.0;
  for (std::size_t t = 0; t < task_.reward_terms.size(); ++t) {
    if (task_.reward_terms[t].kind != RewardKind::kFootImpact) continue;
    for (const int geom : term_ids_[t]) {
      double normal = 0.0;
      for (int c = 0; c < data_->ncon; ++c) {
        const mjContact& contact = data_->contact[c];
        if (contact.geom1 != geom && contact.geom2 != geom) continue;
        mj_contactForce(model_, data_, c, force);
        normal += force[0];
      }
      const double excess = std::max(0.0, normal / weight_ - 1.0);
      penalty += excess * excess;
    }
  }
  return penalty;
}

void Environment::contactForces(const int* bodies, std::size_t count, double* out) const {
  std::fill(out, out + 3 * count, 0.0);
  mjtNum local[6];
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& contact = data_->contact[c];
    const int body1 = model_->geom_bodyid[contact.geom1];
    const int body2 = model_->geom_bodyid[contact.geom2];
    for (std::size_t i = 0; i < count; ++i) {
      if (bodies[i] != body1 && bodies[i] != body2) continue;
      mj_contactForce(model_, data_, c, local);
      // The contact frame's rows are its axes in world coordinates, the first the normal
      // from geom1 to geom2; the force acts on geom2 along it and on geom1 against it.
      const double sign = bodies[i] == body2 ? 1.0 : -1.0;
      for (int axis = 0; axis < 3; ++axis) {
        double world = 0.0;
        for (int row = 0; row < 3; ++row) world += local[row] * contact.frame[3 * row + axis];
        out[3 * i + static_cast<std::size_t>(axis)] += sign * world;
      }
    }
  }
}

}  // namespace trpo_ros
