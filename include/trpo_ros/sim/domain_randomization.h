#pragma once
/// @file domain_randomization.h
/// The task's `randomization:` terms (robustness_spec.h) bound to one MuJoCo model: at
/// every reset each term draws from the environment's generator and the model's fields
/// become nominal (x or +) draw, the nominal values being the model's as loaded, so draws
/// never compound. The draws are part of the simulation state (SimSnapshot::randomization):
/// applying saved draws gives the same model to the last bit.
///
/// Per term, the draws in SimSnapshot order: one (shared by every element) or one per
/// element (per_element), times 3 axes for a body_com_offset. Terms that change masses,
/// inertias, centres of mass, armature or gear are followed by mj_setConst (the model's
/// derived constants: subtree masses, inverse weights, mean inertia). Body masses scale
/// their inertia with them; friction scales the sliding coefficient; joint terms act on
/// every dof of the joint; actuator_strength scales the gear while the controller (and
/// the PD law's tau / gear) keeps the nominal one.

#include <vector>

#include <Eigen/Core>

#include "trpo_ros/sim/random.h"
#include "trpo_ros/sim/task.h"

struct mjModel_;
struct mjData_;

namespace trpo_ros {

class DomainRandomization {
 public:
  DomainRandomization() = default;
  /// Resolves every term's names in `model` and keeps the nominal values of the fields
  /// they change. @throws TaskFileError naming the task file, the key and the model's
  /// valid names (an unknown body, geom, joint or actuator; an added mass that can make a
  /// body's mass <= 0; a range with low > high or a scale <= 0 in a Task built in memory).
  DomainRandomization(const Task& task, const mjModel_* model);

  bool empty() const { return terms_.empty(); }
  /// Draws per reset (SimSnapshot::randomization's size).
  int drawCount() const { return draw_count_; }
  /// The draws in effect (drawCount(); empty before the first draw of a non-empty one).
  const std::vector<double>& draws() const { return draws_; }

  /// New draws from `rng`, applied to `model` (`data` is mj_setConst's workspace: reset it
  /// afterwards).
  void draw(Rng* rng, mjModel_* model, mjData_* data);
  /// @throws std::invalid_argument "SimState.randomization..." naming the entry if `draws`
  /// cannot be applied: a wrong count, a non-finite value, a scale <= 0, a resulting mass
  /// <= 0.
  void check(const std::vector<double>& draws) const;
  /// Applies checked draws (no effect when they equal the ones in effect).
  void apply(const std::vector<double>& draws, mjModel_* model, mjData_* data);

  /// Position mode: the PD gains' factors of actuator `a` (1 unless randomised).
  double stiffnessScale(int a) const { return stiffness_scale_[static_cast<std::size_t>(a)]; }
  double dampingScale(int a) const { return damping_scale_[static_cast<std::size_t>(a)]; }

 private:
  struct BoundTerm {
    RandomizationTerm term;
    std::vector<int> ids;  ///< body, geom, dof or actuator ids (joint terms: every dof)
    std::vector<int> element_of_id;  ///< per id, its element (a joint's dofs share one)
    int elements = 0;
    int first_draw = 0;
    int draws = 0;
  };
  /// Writes nominal (x or +) draws into the model's fields.
  void write(mjModel_* model, mjData_* data);

  std::vector<BoundTerm> terms_;
  int draw_count_ = 0;
  bool needs_set_const_ = false;
  std::vector<double> draws_;
  std::vector<double> nominal_mass_;      ///< per body
  std::vector<double> nominal_inertia_;   ///< 3 per body
  std::vector<double> nominal_ipos_;      ///< 3 per body
  std::vector<double> nominal_friction_;  ///< 3 per geom
  std::vector<double> nominal_damping_;   ///< per dof
  std::vector<double> nominal_armature_;  ///< per dof
  std::vector<double> nominal_gear_;      ///< 6 per actuator
  std::vector<double> stiffness_scale_;
  std::vector<double> damping_scale_;
};

}  // namespace trpo_ros
