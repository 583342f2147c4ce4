#pragma once
/// @file observation_history.h
/// The observation's memory: the `last_action` entries (the previous step's command) and
/// the lagged entries of `history: N` (task.h ObservationEntry::lag). The Environment and
/// the deployed controller (policy_node) both complete Task::observe's output with it, so
/// a deployed controller sees what the simulator gave the policy, bit for bit.
///
/// Per environment step (a control instant): complete(observation) with the new
/// observation, then setLastCommand(command answering it). Padding: before the episode's
/// first observation there is no past; a lagged entry then reads the episode's first value
/// (the oldest there is), and last_action reads 0 (no command given yet: zero effort, or the
/// default pose in position mode, which is what the simulator applies before the first).
/// Allocates nothing after construction.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/sim/task.h"

namespace trpo_ros {

class ObservationHistory {
 public:
  ObservationHistory() = default;
  /// The layout of `task`'s observation (observationSize() entries, controlSize() actions).
  explicit ObservationHistory(const Task& task);

  /// True when the observation has last_action or lagged entries.
  bool active() const { return active_; }
  /// Past observations kept: the largest lag.
  int depth() const { return depth_; }

  /// Episode start: no past, last command 0.
  void clear();
  /// Completes an observation written by Task::observe, in place: last_action entries take
  /// the last command (clipped to their entry's clip), lagged entries the value their lag-0
  /// entry had `lag` completions ago; then records it as the newest.
  /// @throws std::invalid_argument on a wrong size.
  void complete(Eigen::Ref<Eigen::VectorXd> observation);
  /// The same state answered again (a controller offered the state it answered last, at
  /// the same stamp): completes `observation` exactly as the last complete() did, with
  /// the memory and last command it had then, and records it in place of that one.
  void repeat(Eigen::Ref<Eigen::VectorXd> observation);
  /// The command answering the last completed observation: controlSize() entries in action
  /// units (the clamped controls; position mode the clamped actions).
  void setLastCommand(const Eigen::Ref<const Eigen::VectorXd>& command);
  const Eigen::VectorXd& lastCommand() const { return last_command_; }

  /// The remembered past as a SimSnapshot carries it: `past` depth() frames of the lag-0
  /// entries that have a history (frameSize() each), newest first; empty before the first
  /// completion.
  void saveState(std::vector<double>* past, std::vector<double>* last_command) const;
  /// Restores saveState's output. @throws std::invalid_argument naming the field
  /// ("SimState.observation_history", "SimState.last_action") on a wrong size or a
  /// non-finite entry; nothing is changed then.
  void restoreState(const std::vector<double>& past, const std::vector<double>& last_command);
  /// Values per remembered frame.
  int frameSize() const { return static_cast<int>(sources_.size()); }

 private:
  bool active_ = false;
  int depth_ = 0;
  bool started_ = false;
  std::vector<int> last_action_entries_;  ///< observation index of each lag-0 last_action entry
  std::vector<int> last_action_component_;
  std::vector<double> last_action_clip_;
  std::vector<int> sources_;         ///< observation index of each remembered lag-0 entry
  std::vector<int> lagged_entries_;  ///< observation index of each lagged entry
  std::vector<int> lagged_source_;   ///< its frame slot (index into sources_)
  std::vector<int> lagged_lag_;
  /// frameSize() x (depth() + 1): a ring, column head_ the newest; one spare column keeps
  /// the frame the newest replaced, for repeat().
  Eigen::MatrixXd past_;
  int head_ = 0;
  bool started_before_ = false;  ///< started_ before the last complete()
  Eigen::VectorXd last_command_;
  Eigen::VectorXd command_before_;  ///< last_command_ at the last complete()
  Eigen::Index observation_size_ = 0;
};

}  // namespace trpo_ros
