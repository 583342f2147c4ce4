#include "trpo_ros/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace trpo_ros {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw FileError(path + ": " + problem);
}

std::string errnoText() { return std::strerror(errno); }

}  // namespace

std::string stageFile(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::string temp = path + ".tmp.XXXXXX";
  std::vector<char> name(temp.begin(), temp.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  if (fd < 0) fail(path, "cannot create a temporary file beside it: " + errnoText());
  temp = name.data();
  auto abandon = [&](const std::string& problem) {
    const std::string text = problem + ": " + errnoText();
    ::close(fd);
    ::unlink(temp.c_str());
    fail(path, text);
  };
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      abandon("write failed");
    }
    written += static_cast<std::size_t>(n);
  }
  // mkstemp creates 0600; the files written are ordinary data.
  if (::fchmod(fd, 0644) != 0) abandon("chmod failed");
  if (::fsync(fd) != 0) abandon("fsync failed");
  if (::close(fd) != 0) {
    const std::string text = "close failed: " + errnoText();
    ::unlink(temp.c_str());
    fail(path, text);
  }
  return temp;
}

void commitStagedFile(const std::string& temp, const std::string& path) {
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string text = "rename failed: " + errnoText();
    ::unlink(temp.c_str());
    fail(path, text);
  }
  // The rename is durable only once the folder's entry is on disk.
  const std::size_t slash = path.rfind('/');
  const std::string folder = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

void writeFileAtomically(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  commitStagedFile(stageFile(path, bytes), path);
}

std::vector<std::uint8_t> readFileBytes(const std::string& path, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) fail(path, "cannot open for reading: " + errnoText());
  const std::streamoff size = in.tellg();
  if (size < 0) fail(path, "cannot determine the file size");
  if (static_cast<std::uint64_t>(size) > max_bytes) {
    fail(path, "file is " + std::to_string(size) + " bytes, larger than the " +
                   std::to_string(max_bytes) + " bytes any valid file can have");
  }
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    fail(path, "read failed");
  }
  return bytes;
}

}  // namespace trpo_ros
