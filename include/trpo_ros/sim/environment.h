#pragma once
/// @file environment.h
/// A task's MuJoCo simulation: model loading with clear errors, reset with noise,
/// step with clamping and frame skip, observation, reward, termination and truncation,
/// and exact snapshot/restore of the state.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/sim/random.h"
#include "trpo_ros/sim/sim_state.h"
#include "trpo_ros/sim/task.h"

struct mjModel_;
struct mjData_;

namespace trpo_ros {

/// A model file that is missing, malformed, or does not fit its task. The message
/// names the file and the problem.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Which task to simulate and where its model is.
struct EnvironmentSettings {
  std::string task = "cartpole";  ///< one of taskNames()
  /// Folder holding <robot>.xml (the package's urdf/ folder); used when model_file is empty.
  std::string model_directory;
  std::string model_file;         ///< explicit model path; overrides model_directory
  std::uint64_t seed = 0;         ///< reset-noise generator seed
  std::uint64_t stream = 0;       ///< reset-noise stream, e.g. the worker id
};

/// Outcome of one environment step.
struct StepResult {
  double reward = 0.0;
  bool terminated = false;  ///< a healthy bound was violated: terminal, value 0 after it
  bool truncated = false;   ///< episode limit reached without termination: bootstrap
  bool done() const { return terminated || truncated; }
};

/// One MuJoCo model + data running one task. Not thread-safe; one per thread. All
/// model joints must be 1-DOF (hinge or slide), so joint i has position qpos[i] and
/// velocity qvel[i]: exactly what a sensor_msgs/JointState carries.
///
/// step() and reset() allocate nothing; snapshot() allocates nothing once the target's
/// vectors have the right sizes.
class Environment {
 public:
  /// Loads the task's model. @throws std::invalid_argument for an unknown task or no
  /// model path; ModelError for a missing or malformed file (with MuJoCo's message) or
  /// a model whose joints or actuators do not fit the task.
  explicit Environment(const EnvironmentSettings& settings);
  ~Environment();
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;

  const Task& task() const { return task_; }
  const std::string& modelFile() const { return model_file_; }

  /// New episode: qpos = qpos0 + U(-s, s), qvel = U(-s, s) (s = task().reset_noise),
  /// time 0, controls 0, episode step 0, drawn from the environment's generator.
  void reset();
  /// Re-seeds the reset-noise generator (the next reset() uses it).
  void seed(std::uint64_t seed, std::uint64_t stream = 0) { rng_.seed(seed, stream); }

  /// One environment step with a policy action (actionSize(): controls, or the index
  /// of a discrete task): the control is clamped to the control range and applied for
  /// frame_skip MuJoCo steps. @throws std::invalid_argument on a bad action.
  StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action);
  /// Same with a control vector (controlSize(), e.g. a JointGroupEffortController
  /// command), clamped to the control range. @throws std::invalid_argument on a wrong
  /// size or a non-finite entry.
  StepResult stepControl(const Eigen::Ref<const Eigen::VectorXd>& control);

  /// Observation of the current state (observationSize()), computed by
  /// Task::observe from the joint positions and velocities.
  const Eigen::VectorXd& observation() const { return observation_; }
  /// True when the current state violates a healthy bound.
  bool isTerminal() const;

  int observationSize() const { return task_.observationSize(); }
  int actionSize() const { return task_.actionSize(); }
  int controlSize() const { return task_.controlSize(); }
  bool isDiscrete() const { return task_.isDiscrete(); }
  int numActions() const { return task_.numActions(); }

  /// Environment steps since the last reset.
  int episodeStep() const { return episode_step_; }
  /// Seconds per environment step: frame_skip * timestep.
  double dt() const { return dt_; }
  /// Simulated seconds since the last reset.
  double time() const;

  /// Model joints in qpos order (all 1-DOF).
  const std::vector<std::string>& jointNames() const { return joint_names_; }
  /// Current joint positions (m, rad) and velocities (m/s, rad/s), jointNames() order.
  Eigen::Map<const Eigen::VectorXd> jointPositions() const;
  Eigen::Map<const Eigen::VectorXd> jointVelocities() const;
  /// Actuators in control order (= task().actuators).
  const std::vector<std::string>& actuatorNames() const { return task_.actuators; }
  /// Control range per actuator; +-infinity where the model sets no limit.
  const Eigen::VectorXd& controlLow() const { return control_low_; }
  const Eigen::VectorXd& controlHigh() const { return control_high_; }
  /// The control last applied (clamped), controlSize().
  Eigen::Map<const Eigen::VectorXd> control() const;

  /// Snapshot of everything that determines the future (sim_state.h).
  SimSnapshot snapshot() const;
  /// Same into an existing state, reusing its vectors' storage.
  void snapshot(SimSnapshot* state) const;
  /// Restores a snapshot. @throws std::invalid_argument, naming the field, if the task
  /// differs, a size does not fit the model, an entry is not finite, the generator
  /// state is invalid, or episode_step exceeds the episode limit. Nothing is changed
  /// when it throws.
  void restore(const SimSnapshot& state);

  /// The MuJoCo model and data, for stepping or rendering outside the task (e.g. the
  /// raw-stepping benchmark, TF publishing). Changing the data bypasses the task.
  const mjModel_* model() const { return model_; }
  mjData_* data() { return data_; }
  const mjData_* data() const { return data_; }

 private:
  void load();
  void checkModelFitsTask();
  void updateObservation();
  /// Sum over impact geoms of max(0, F / (M g) - 1)^2 at the current contacts.
  double impactNow() const;

  Task task_;
  std::string model_file_;
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
  std::vector<std::string> joint_names_;
  JointBinding binding_;
  std::vector<int> impact_geom_ids_;
  double weight_ = 0.0;  ///< total robot mass times gravity (N)
  Eigen::VectorXd control_low_;
  Eigen::VectorXd control_high_;
  Eigen::VectorXd action_control_;  ///< scratch: control of the action being stepped
  Eigen::VectorXd observation_;
  Rng rng_;
  int episode_step_ = 0;
  double dt_ = 0.0;
};

}  // namespace trpo_ros
