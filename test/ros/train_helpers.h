#pragma once
/// @file train_helpers.h
/// Shared by the training-graph rostests (train*, learner*, resume*): calling
/// /learner/update, waiting for a service, killing a node of the graph with SIGKILL.

#include <signal.h>
#include <sys/types.h>

#include <string>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <ros/network.h>
#include <xmlrpcpp/XmlRpc.h>

#include <trpo_ros/Update.h>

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

}  // namespace test
}  // namespace trpo_ros
