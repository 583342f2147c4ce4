#pragma once
/// @file run_folder.h
/// The output folder of a training run (learner_node's ~output):
///  - progress.csv: one row per iteration (progress_csv.h);
///  - checkpoint.bin: the trainer (Trainer::checkpointBytes), what a resume trusts;
///  - policy.trpo: the deployable policy file of the checkpoint's policy;
///  - settings.yaml: what the run trains with, one "key: value" per setting, so that a
///    resume with other settings can be refused with each difference named.
/// Every file is replaced atomically and an iteration's files all or nothing
/// (iteration_outputs.h): a crash leaves each file old or new; temporary files of
/// writes a crash cut short are removed when the folder is opened.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "trpo_ros/core/trainer.h"

namespace trpo_ros {

/// The settings a run records, in order: (key, value as text).
using RunSettings = std::vector<std::pair<std::string, std::string>>;

class RunFolder {
 public:
  /// Creates `folder` if needed and removes the temporary files of cut writes.
  /// @throws std::filesystem::filesystem_error if it cannot be created or listed.
  explicit RunFolder(const std::string& folder);

  const std::string& progressPath() const { return progress_path_; }
  const std::string& checkpointPath() const { return checkpoint_path_; }
  const std::string& policyPath() const { return policy_path_; }
  const std::string& settingsPath() const { return settings_path_; }

  bool hasCheckpoint() const;
  bool hasSettings() const;

  /// The settings recorded in settings.yaml that differ from `run`, as
  /// "key before (now after)", comma separated; "" when all agree. A key missing from
  /// the file reads "(not recorded)", unless `defaults` gives it the value it has in
  /// `run`: a knob newer than the run's settings.yaml, at its default, is no difference.
  /// @throws std::invalid_argument naming the file if it is not a YAML map.
  std::string settingsDifferences(const RunSettings& run, const RunSettings& defaults = {}) const;
  /// Replaces settings.yaml with `run`. @throws FileError.
  void writeSettings(const RunSettings& run) const;

  /// Cuts progress.csv back to the rows of iterations 1..`iteration` (rows written after
  /// the last checkpoint, and a last line a crash cut short, are dropped).
  /// @return whether the file changed; *wall_seconds (if given) is the wall_seconds of
  ///         the last row kept (0 if none). @throws FileError.
  bool cutProgress(std::uint64_t iteration, double* wall_seconds) const;

  /// Appends the row of `result` to progress.csv and replaces policy.trpo with
  /// `policy_bytes` and checkpoint.bin with `checkpoint_bytes` (in that order, the
  /// checkpoint last), all or nothing. @throws FileError.
  void writeIteration(const IterationResult& result, double wall_seconds,
                      double sampling_seconds, const std::vector<std::uint8_t>& policy_bytes,
                      const std::vector<std::uint8_t>& checkpoint_bytes) const;

 private:
  std::string folder_, progress_path_, checkpoint_path_, policy_path_, settings_path_;
};

}  // namespace trpo_ros
