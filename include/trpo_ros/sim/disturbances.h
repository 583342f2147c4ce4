#pragma once
/// @file disturbances.h
/// What the world does to a policy that the model does not: noisy sensors
/// (`observation_noise`), a late actuator (`action_delay`) and pushes (`perturbation`),
/// drawn from the environment's generator (robustness_spec.h for the file's terms). Each
/// keeps what determines its future in a SimSnapshot. Times are MuJoCo steps since the
/// episode's reset (an environment step is frame_skip of them).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/sim/random.h"
#include "trpo_ros/sim/task.h"

struct mjModel_;
struct mjData_;

namespace trpo_ros {

/// observation_noise resolved per observation entry: entry i gets U(-s_i, s_i) or
/// N(0, s_i^2). Lagged and last_action entries get none (a history keeps its noisy past).
class ObservationNoise {
 public:
  ObservationNoise() = default;
  explicit ObservationNoise(const Task& task);
  bool empty() const { return entries_.empty(); }
  /// Fills `noise` (observationSize(); zero where no noise) from `rng`. Allocates nothing.
  void draw(Rng* rng, Eigen::Ref<Eigen::VectorXd> noise);

 private:
  std::vector<int> entries_;  ///< noisy entries, in observation order
  std::vector<double> scale_;
  std::vector<bool> normal_;
  Eigen::VectorXd normal_draws_;  ///< scratch: one N(0, 1) per noisy entry
};

/// action_delay: each command takes effect `delaySteps()` MuJoCo steps after the step that
/// gives it (drawn per episode: round(d / timestep), d ~ U(low, high) s); until the
/// episode's first command takes effect the reset's command acts (zero controls, or the
/// default pose in position mode).
class CommandDelay {
 public:
  CommandDelay() = default;
  /// @param commands size of a command (controlSize()); @param timestep MuJoCo seconds.
  CommandDelay(const DelayRange& range, int commands, double timestep, int frame_skip);
  bool enabled() const { return enabled_; }
  int delaySteps() const { return delay_steps_; }

  /// Episode start: draws the delay, forgets queued commands.
  void reset(Rng* rng);
  /// Queues a command given at MuJoCo step `now`.
  void give(std::int64_t now, const Eigen::Ref<const Eigen::VectorXd>& command);
  /// The command that takes effect at MuJoCo step `now` (written to *command), if one does.
  bool due(std::int64_t now, Eigen::Ref<Eigen::VectorXd> command);

  /// SimSnapshot form: the delay, and the queued commands (oldest first, `commands` values
  /// each) with the MuJoCo step each takes effect at.
  void saveState(std::uint32_t* delay_steps, std::vector<double>* queued,
                 std::vector<std::uint32_t>* due_steps) const;
  /// @throws std::invalid_argument naming the SimState field: a delay past the range's,
  /// queue sizes that differ, a non-finite command, steps not increasing or already past
  /// (`now`, the restored MuJoCo step).
  void restoreState(std::uint32_t delay_steps, const std::vector<double>& queued,
                    const std::vector<std::uint32_t>& due_steps, std::int64_t now);

 private:
  bool enabled_ = false;
  DelayRange range_;
  double timestep_ = 0.0;
  int commands_ = 0;
  int delay_steps_ = 0;
  int max_delay_steps_ = 0;
  /// Ring of queued commands: columns, the oldest at head_, count_ of them.
  Eigen::MatrixXd queue_;
  std::vector<std::int64_t> due_;
  int head_ = 0;
  int count_ = 0;
};

/// observation_delay: the policy reads the sensors of k = round(d / dt) environment steps
/// before (drawn per episode, d ~ U(low, high) s, dt the environment step): a stale
/// reading, noise included. Before the episode has k steps, its first reading. The
/// observation's memory (last_action, history) is the controller's and is not delayed.
class ObservationDelay {
 public:
  ObservationDelay() = default;
  /// @param size observation entries; @param dt environment step (s).
  ObservationDelay(const DelayRange& range, int size, double dt);
  bool enabled() const { return enabled_; }
  int delaySteps() const { return delay_steps_; }
  /// Episode start: draws the delay, forgets the readings.
  void reset(Rng* rng);
  /// Records this step's reading and replaces it with the one delaySteps() steps older.
  void delay(Eigen::Ref<Eigen::VectorXd> reading);
  /// SimSnapshot form: the delay (environment steps) and the readings kept, newest first
  /// (size values each).
  void saveState(std::uint32_t* delay_steps, std::vector<double>* readings) const;
  /// @throws std::invalid_argument naming the SimState field: a delay past the range's,
  /// a reading count that is not a whole number of readings or more than kept, a
  /// non-finite value.
  void restoreState(std::uint32_t delay_steps, const std::vector<double>& readings);

 private:
  bool enabled_ = false;
  DelayRange range_;
  double dt_ = 0.0;
  int delay_steps_ = 0;
  int max_delay_steps_ = 0;
  Eigen::MatrixXd readings_;  ///< size x (max delay + 1): a ring, column head_ the newest
  int head_ = 0;
  int count_ = 0;             ///< readings kept (at most max delay + 1)
};

/// perturbation: pushes on bodies at random intervals. A velocity push of dv (m/s, per
/// listed world axis) is the force m dv / timestep on the body for one MuJoCo step, m the
/// mass of the body's subtree in the model as drawn (an unconstrained subtree gains dv); a force push holds a
/// force F (N) for round(duration / timestep) MuJoCo steps (at least one). Each push draws
/// its values (U(low, high) per axis) when it starts, and the time to the next push.
class PushSchedule {
 public:
  PushSchedule() = default;
  /// @throws TaskFileError naming the key and the model's bodies for an unknown body.
  PushSchedule(const Task& task, const mjModel_* model);
  bool empty() const { return pushes_.empty(); }

  /// Episode start: no push acting, the first one an interval away.
  void reset(Rng* rng);
  /// Sets the pushes acting during MuJoCo step `now` into data->xfrc_applied (starting
  /// the ones due), before mj_step.
  void apply(std::int64_t now, Rng* rng, const mjModel_* model, mjData_* data);

  /// SimSnapshot form, per term: the step its next push starts, the steps its current push
  /// still acts, and its force (3 values, N, world frame).
  void saveState(std::vector<std::uint32_t>* next, std::vector<std::uint32_t>* remaining,
                 std::vector<double>* force) const;
  /// @throws std::invalid_argument naming the SimState field on wrong sizes, non-finite
  /// forces or a next push already past `now`.
  void restoreState(const std::vector<std::uint32_t>& next, const std::vector<std::uint32_t>& remaining,
                    const std::vector<double>& force, std::int64_t now);
  /// Writes the acting forces into data->xfrc_applied (after a restore).
  void write(mjData_* data) const;

 private:
  struct Push {
    PushTerm term;
    int body = 0;
    int pulse_steps = 1;        ///< MuJoCo steps a push acts
    std::int64_t next = 0;
    int remaining = 0;
    double force[3] = {0.0, 0.0, 0.0};
  };
  std::int64_t interval(const Push& push, Rng* rng) const;

  std::vector<Push> pushes_;
  double timestep_ = 0.0;
};

}  // namespace trpo_ros
