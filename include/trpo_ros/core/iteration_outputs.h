#pragma once
/// @file iteration_outputs.h
/// The files one training iteration leaves behind, written all or nothing: a row
/// appended to progress.csv and whole files (policy file, trainer checkpoint) replaced.
///
/// Order: every whole file is first staged (a temporary file beside it, written and
/// fsynced), then the row is appended and fsynced, then the staged files are renamed
/// over their destinations in the order given; the last one (the checkpoint) is the
/// commit point a resume reads. If anything fails, what was done is undone before the
/// error is thrown: staged files are removed, progress.csv is cut back to its previous
/// length, and files already renamed get their previous bytes back (or are removed if
/// there were none). So a full disk, a read-only or vanished folder leaves the outputs
/// as they were before the iteration. A crash (kill -9, power loss) at any moment
/// leaves each file either old or new, never partial; resume then trusts the
/// checkpoint and cuts progress.csv back to it (learner_ros.h).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace trpo_ros {

/// A whole file to replace, and what it held before (nullopt: it did not exist).
struct OutputFile {
  std::string path;
  std::vector<std::uint8_t> bytes;
  std::optional<std::vector<std::uint8_t>> previous;
};

/// Appends `row` to `progress_path` (with `header` and a newline first when the file is
/// new or empty) and replaces `files` in order, all or nothing (file comment).
/// An empty progress_path writes no row.
/// @throws FileError naming the file and the system's reason (e.g. "No space left
///         on device"); if undoing a step failed as well, the message says so.
void writeIterationOutputs(const std::string& progress_path, const std::string& header,
                           const std::string& row, const std::vector<OutputFile>& files);

}  // namespace trpo_ros
