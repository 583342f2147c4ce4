#pragma once
/// @file train_helpers.h
/// Shared by the training-graph rostests (train*, learner*, resume*): calling
/// /learner/update, waiting for a service, killing a node of the graph with SIGKILL,
/// starting learner_node as a child process, reading a file the learner wrote.

#include <fcntl.h>
#include <signal.h>
#include <sys/types.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <ros/network.h>
#include <xmlrpcpp/XmlRpc.h>

#include <trpo_ros/Update.h>

extern char** environ;

namespace trpo_ros {
namespace test {

/// The pid of a running node, asked through the master and the node's own XML-RPC
/// server (as `rosnode info` does); -1 if it cannot be reached.
inline int nodePid(const std::string& node_name) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node_name;
  if (!ros::master::execute("lookupNode", args, result, payload, false)) return -1;
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port)) return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue pid_args, pid_result;
  pid_args[0] = ros::this_node::getName();
  if (!client.execute("getPid", pid_args, pid_result) || pid_result.size() < 3) return -1;
  return static_cast<int>(pid_result[2]);
}

/// SIGKILL to a node of the graph (no clean shutdown: it stays registered with the
/// master, as a crashed or unplugged worker does). Returns false if it was not found.
inline bool killNode(const std::string& node_name) {
  const int pid = nodePid(node_name);
  return pid > 0 && ::kill(pid, SIGKILL) == 0;
}

/// True when the master lists `node_name` among the subscribers of `topic`.
inline bool isSubscriber(const std::string& node_name, const std::string& topic) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  if (!ros::master::execute("getSystemState", args, result, payload, false)) return false;
  XmlRpc::XmlRpcValue& subscribers = payload[1];  // [[topic, [node, ...]], ...]
  for (int i = 0; i < subscribers.size(); ++i) {
    if (static_cast<std::string>(subscribers[i][0]) != topic) continue;
    for (int j = 0; j < subscribers[i][1].size(); ++j) {
      if (static_cast<std::string>(subscribers[i][1][j]) == node_name) return true;
    }
  }
  return false;
}

/// Calls /learner/update for `iterations` iterations; false if the call itself failed.
inline bool callUpdate(std::uint32_t iterations, trpo_ros::Update* update) {
  update->request.iterations = iterations;
  return ros::service::call("/learner/update", *update);
}

/// learner_node of the same build: the test binary sits beside it.
inline std::string learnerExecutable() {
  char path[4096];
  const ssize_t n = ::readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (n <= 0) return "learner_node";
  std::string self(path, static_cast<std::size_t>(n));
  return self.substr(0, self.rfind('/')) + "/learner_node";
}

/// Starts learner_node as /learner with its stdout and stderr appended to `log`, line
/// by line (what a killed instance printed is kept), and none of this node's sockets.
inline pid_t startLearner(const std::string& log) {
  const std::string executable = learnerExecutable();
  std::vector<std::string> variables = {"ROSCONSOLE_STDOUT_LINE_BUFFERED=1"};
  for (char** v = environ; *v != nullptr; ++v) variables.emplace_back(*v);
  std::vector<char*> envp;
  for (std::string& v : variables) envp.push_back(v.data());
  envp.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
    }
    ::close_range(3, ~0U, 0);
    char* const argv[] = {const_cast<char*>(executable.c_str()),
                          const_cast<char*>("__name:=learner"), nullptr};
    ::execve(executable.c_str(), argv, envp.data());
    ::_exit(127);
  }
  return pid;
}

/// A file's whole content, byte for byte ("" when it cannot be read).
inline std::string fileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace test
}  // namespace trpo_ros
