#pragma once
/// @file ros_harness.h
/// What the benchmarks that run ROS nodes share: a private ROS master on a free loopback
/// port, child processes stopped when the benchmark ends, and small clock helpers.

#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <ros/ros.h>

namespace bench {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Process groups of the children started (Children), stopped by fail().
inline std::vector<pid_t>& liveChildren() {
  static std::vector<pid_t> pids;
  return pids;
}

/// Prints "<program>: problem", kills the children started, exits with status 1.
[[noreturn]] inline void fail(const std::string& problem) {
  std::fprintf(stderr, "%s: %s\n", program_invocation_short_name, problem.c_str());
  for (pid_t pid : liveChildren()) ::kill(-pid, SIGKILL);
  std::exit(1);
}

/// The 1-minute load average, to read wall-clock numbers against.
inline std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string first;
  in >> first;
  return first.empty() ? "unknown" : first;
}

inline int freeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(address);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    fail("no free loopback port");
  }
  const int port = ntohs(address.sin_port);
  ::close(fd);
  return port;
}

/// Child processes the benchmark started: each in a process group of its own, stopped
/// (SIGINT to the group, then SIGKILL) when this object goes.
class Children {
 public:
  Children() = default;
  Children(const Children&) = delete;
  Children& operator=(const Children&) = delete;
  ~Children() {
    for (pid_t pid : pids_) stop(pid);
  }

  /// Starts `command`; its output goes to `log` ("": discarded).
  pid_t start(const std::vector<std::string>& command, const std::string& log = "") {
    const pid_t pid = ::fork();
    if (pid < 0) fail("fork failed");
    if (pid == 0) {
      ::setpgid(0, 0);
      std::vector<char*> argv;
      for (const std::string& arg : command) argv.push_back(const_cast<char*>(arg.c_str()));
      argv.push_back(nullptr);
      const int fd = ::open(log.empty() ? "/dev/null" : log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd < 0) ::_exit(126);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::execvp(argv[0], argv.data());
      ::_exit(127);
    }
    pids_.push_back(pid);
    liveChildren().push_back(pid);
    return pid;
  }

  /// Waits for `pid` to exit by itself; its exit status, or -1 after `timeout` seconds.
  int wait(pid_t pid, double timeout) {
    const Clock::time_point start = Clock::now();
    int status = 0;
    while (secondsSince(start) < timeout) {
      const pid_t done = ::waitpid(pid, &status, WNOHANG);
      if (done == pid) {
        forget(pid);
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }

  /// SIGINT to the child's group, SIGKILL after 5 s.
  void stop(pid_t pid) {
    ::kill(-pid, SIGINT);
    for (int i = 0; i < 50 && ::waitpid(pid, nullptr, WNOHANG) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (::kill(pid, 0) == 0) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    forget(pid);
  }

 private:
  void forget(pid_t pid) {
    std::vector<pid_t>& live = liveChildren();
    for (std::size_t i = 0; i < live.size(); ++i) {
      if (live[i] == pid) {
        live.erase(live.begin() + static_cast<long>(i));
        break;
      }
    }
    for (std::size_t i = 0; i < pids_.size(); ++i) {
      if (pids_[i] == pid) {
        pids_.erase(pids_.begin() + static_cast<long>(i));
        return;
      }
    }
  }
  std::vector<pid_t> pids_;
};

/// The path of executable `name` in this benchmark's folder (devel/lib/trpo_ros).
inline std::string besideMe(const std::string& name) {
  char path[4096];
  const ssize_t n = ::readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (n <= 0) fail("cannot find my own executable");
  const std::string self(path, static_cast<std::size_t>(n));
  return self.substr(0, self.rfind('/')) + "/" + name;
}

/// Points this process's ROS environment at a free loopback port (ROS_MASTER_URI;
/// ROS_HOSTNAME localhost unless ROS_IP is set), so child nodes join that graph.
/// @return the port.
inline int usePrivateMasterPort() {
  const int port = freeLoopbackPort();
  ::setenv("ROS_MASTER_URI", ("http://localhost:" + std::to_string(port)).c_str(), 1);
  if (std::getenv("ROS_IP") == nullptr) ::setenv("ROS_HOSTNAME", "localhost", 1);
  return port;
}

/// Starts a master on `port`, ros::init's this process as `name`, and waits for both.
inline void startMaster(Children* children, int port, int argc, char** argv, const char* name) {
  children->start({"rosmaster", "--core", "-p", std::to_string(port)});
  ros::init(argc, argv, name, ros::init_options::NoSigintHandler);
  const Clock::time_point waiting = Clock::now();
  while (!ros::master::check()) {
    if (secondsSince(waiting) > 30.0) fail("the ROS master did not start");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace bench
