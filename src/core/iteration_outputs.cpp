#include "trpo_ros/core/iteration_outputs.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "trpo_ros/core/atomic_file.h"

namespace trpo_ros {
namespace {

std::string errnoText() { return std::strerror(errno); }

/// Appends and fsyncs; @return the file's length before (for the undo).
off_t appendDurably(const std::string& path, const std::string& header, const std::string& row) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw FileError(path + ": cannot open for appending: " + errnoText());
  const off_t before = ::lseek(fd, 0, SEEK_END);
  if (before < 0) {
    const std::string text = errnoText();
    ::close(fd);
    throw FileError(path + ": cannot seek: " + text);
  }
  const std::string data = before == 0 ? header + "\n" + row : row;
  const char* p = data.data();
  std::size_t left = data.size();
  std::string problem;
  while (left > 0 && problem.empty()) {
    const ssize_t written = ::write(fd, p, left);
    if (written < 0 && errno == EINTR) continue;
    if (written <= 0) {
      problem = "write failed: " + (written < 0 ? errnoText() : std::string("nothing written"));
      break;
    }
    p += written;
    left -= static_cast<std::size_t>(written);
  }
  if (problem.empty() && ::fsync(fd) != 0) problem = "fsync failed: " + errnoText();
  if (!problem.empty()) {
    // A partial row must not stay: a resume would read it as a row.
    if (::ftruncate(fd, before) == 0) ::fsync(fd);
    ::close(fd);
    throw FileError(path + ": " + problem);
  }
  ::close(fd);
  return before;
}

/// Cuts `path` back to `length` bytes; @return "" or what failed.
std::string truncateTo(const std::string& path, off_t length) {
  const int fd = ::open(path.c_str(), O_WRONLY);
  if (fd < 0) return path + ": cannot reopen to undo the row: " + errnoText();
  std::string problem;
  if (::ftruncate(fd, length) != 0 || ::fsync(fd) != 0) {
    problem = path + ": cannot undo the row: " + errnoText();
  }
  ::close(fd);
  return problem;
}

}  // namespace

void writeIterationOutputs(const std::string& progress_path, const std::string& header,
                           const std::string& row, const std::vector<OutputFile>& files) {
  std::vector<std::string> staged;
  auto removeStaged = [&](std::size_t from) {
    for (std::size_t i = from; i < staged.size(); ++i) ::unlink(staged[i].c_str());
  };
  try {
    for (const OutputFile& file : files) staged.push_back(stageFile(file.path, file.bytes));
  } catch (const FileError&) {
    removeStaged(0);
    throw;
  }
  off_t before = 0;
  if (!progress_path.empty()) {
    try {
      before = appendDurably(progress_path, header, row);
    } catch (const FileError&) {
      removeStaged(0);
      throw;
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    try {
      commitStagedFile(staged[i], files[i].path);
    } catch (const FileError& error) {
      removeStaged(i + 1);
      std::string undo_problems;
      for (std::size_t j = 0; j < i; ++j) {
        try {
          if (files[j].previous) {
            writeFileAtomically(files[j].path, *files[j].previous);
          } else if (::unlink(files[j].path.c_str()) != 0) {
            undo_problems += "; " + files[j].path + ": cannot remove: " + errnoText();
          }
        } catch (const FileError& undo) {
          undo_problems += std::string("; ") + undo.what();
        }
      }
      if (!progress_path.empty()) {
        const std::string problem = truncateTo(progress_path, before);
        if (!problem.empty()) undo_problems += "; " + problem;
      }
      if (undo_problems.empty()) throw;
      throw FileError(std::string(error.what()) +
                      "; undoing the iteration's other writes failed too" + undo_problems);
    }
  }
}

}  // namespace trpo_ros
