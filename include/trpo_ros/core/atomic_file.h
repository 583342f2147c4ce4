#pragma once
/// @file atomic_file.h
/// Whole-file writes that a crash cannot leave half done (policy files, checkpoints,
/// settings, progress.csv rewrites): a temporary file beside the destination
/// (PATH.tmp.XXXXXX) is written and fsynced, then renamed over the destination, and the
/// folder fsynced. A crash leaves either the old file or the new one; a crash before
/// the rename leaves the temporary file (RunFolder removes those).

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace trpo_ros {

/// A file that cannot be read or written; the message names the file and the system's
/// reason (e.g. "No space left on device").
class FileError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Writes `bytes` to `path` atomically (stageFile, then commitStagedFile).
/// @throws FileError on an I/O error; `path` is then untouched.
void writeFileAtomically(const std::string& path, const std::vector<std::uint8_t>& bytes);
/// The first half of writeFileAtomically: writes `bytes` to a new temporary file beside
/// `path` (mode 0644) and fsyncs it; `path` is untouched.
/// @return the temporary file's path. @throws FileError (nothing left behind).
std::string stageFile(const std::string& path, const std::vector<std::uint8_t>& bytes);
/// The second half: renames the staged `temp` over `path` and fsyncs the folder.
/// @throws FileError if the rename fails (`temp` is removed, `path` untouched).
void commitStagedFile(const std::string& temp, const std::string& path);
/// Reads a whole file of at most `max_bytes` bytes.
/// @throws FileError if it cannot be read or is larger.
std::vector<std::uint8_t> readFileBytes(const std::string& path, std::size_t max_bytes);

}  // namespace trpo_ros
