/// @file controller.cpp
/// `./trpo bench controller`: latency of the policy node as a controller, from publishing
/// a sensor_msgs/JointState to receiving the std_msgs/Float64MultiArray command it
/// answers, against the policy's own inference time (observation + mean action)
/// in-process, in one run. Hopper, 64-64 tanh Gaussian policy. Two paths:
///  - TCP: a policy_node process over loopback (TCP_NODELAY), as a driver in another
///    process sees it;
///  - nodelet: trpo_ros/PolicyNodelet loaded into this process by a nodelet loader (as
///    a nodelet manager does), messages published and received as shared pointers:
///    zero-copy, intra-process.
/// Each path is measured with the node's joint states handled inline (the default,
/// ~inline_joint_states true: in the delivering thread) and queued for the node's
/// spinner (false, the old behaviour), to show what the node's own threading adds.
/// This client takes the time of arrival in the thread that delivers the command
/// (roscpp's network thread, or for the nodelet the node's publishing call), so its own
/// callback queue is not measured.
///
/// The bench starts what it needs: a rosmaster if none answers at ROS_MASTER_URI, and
/// policy nodes under names and topics of their own (so a running graph is not
/// disturbed); it stops them and removes its policy file at the end. Round trips are one
/// at a time, 1 ms apart (a controller's joint states come periodically, not back to
/// back). Inline and queued are measured interleaved, one round trip on each in turn,
/// so both see the same machine load. A last TCP run with the node and this client at SCHED_FIFO (policy_node
/// ~realtime_priority) shows how much of the tail is the machine's other work.

#include <netdb.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <boost/make_shared.hpp>
#include <nodelet/loader.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>

#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/ros/policy_ros.h"
#include "trpo_ros/sim/task.h"

namespace {

using Clock = std::chrono::steady_clock;

constexpr int kWarmup = 200;
constexpr int kRoundTrips = 5000;
constexpr int kInferenceCalls = 20000;

double micros(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

double percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  const std::size_t index = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5);
  return values[index];
}

/// Host and port of a ROS_MASTER_URI such as http://localhost:11311/.
void parseMasterUri(const std::string& uri, std::string* host, std::string* port) {
  std::string rest = uri.substr(uri.find("://") == std::string::npos ? 0 : uri.find("://") + 3);
  rest = rest.substr(0, rest.find('/'));
  const std::size_t colon = rest.rfind(':');
  *host = colon == std::string::npos ? rest : rest.substr(0, colon);
  *port = colon == std::string::npos ? "11311" : rest.substr(colon + 1);
}

bool accepts(const std::string& host, const std::string& port) {
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* result = nullptr;
  if (getaddrinfo(host.c_str(), port.c_str(), &hints, &result) != 0) return false;
  bool ok = false;
  for (addrinfo* a = result; a != nullptr && !ok; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    ok = connect(fd, a->ai_addr, a->ai_addrlen) == 0;
    close(fd);
  }
  freeaddrinfo(result);
  return ok;
}

/// A child process started with fork/exec, stopped with SIGINT (then SIGKILL) when
/// this object goes away.
class Child {
 public:
  Child(const std::string& what, const std::vector<std::string>& argv) : what_(what) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    std::fflush(nullptr);  // or the child would write this process's buffered output again
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed for " + what);
    if (pid_ == 0) {
      // Quiet child: its stdout (ROS INFO lines) would interleave with the results.
      if (freopen("/dev/null", "w", stdout) == nullptr) _exit(127);
      execv(args[0], args.data());
      std::perror(args[0]);
      _exit(127);
    }
  }
  ~Child() { stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    return true;
  }

  void stop() {
    if (pid_ <= 0) return;
    for (int signal_number : {SIGINT, SIGKILL}) {
      kill(pid_, signal_number);
      for (int i = 0; i < 100; ++i) {
        int status = 0;
        if (waitpid(pid_, &status, WNOHANG) == pid_) {
          pid_ = -1;
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
  }

 private:
  std::string what_;
  pid_t pid_ = -1;
};

/// Removes a file when it goes away.
struct TemporaryFile {
  std::string path;
  ~TemporaryFile() { std::remove(path.c_str()); }
};

std::string executableDirectory() {
  char buffer[4096];
  const ssize_t n = readlink("/proc/self/exe", buffer, sizeof(buffer) - 1);
  if (n <= 0) throw std::runtime_error("cannot read /proc/self/exe");
  const std::string path(buffer, static_cast<std::size_t>(n));
  return path.substr(0, path.rfind('/'));
}

trpo_ros::PolicyFileContents benchPolicy(const trpo_ros::Task& task) {
  trpo_ros::PolicyArchitecture architecture;
  architecture.distribution = "gaussian";
  architecture.observation_size = task.observationSize();
  architecture.action_size = task.controlSize();
  architecture.hidden_sizes = {64, 64};
  architecture.output_scale = 1.0;  // actions of order 1, as a trained policy gives
  trpo_ros::StochasticPolicy policy(architecture, 1);
  trpo_ros::PolicyFileContents contents = trpo_ros::policyFileContents(policy);
  contents.task = task.name;
  contents.joint_names = task.observationJoints();
  contents.action_low = Eigen::VectorXd::Constant(task.controlSize(), -1.0);
  contents.action_high = Eigen::VectorXd::Constant(task.controlSize(), 1.0);
  return contents;
}

/// The hopper's joint state: every joint, near the standing pose.
sensor_msgs::JointState jointState(const std::vector<std::string>& joints, int k) {
  sensor_msgs::JointState msg;
  msg.name = joints;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    msg.position.push_back(0.01 * static_cast<double>((k + 3 * i) % 17) + (i == 1 ? 1.25 : 0.0));
    msg.velocity.push_back(0.1 * static_cast<double>((k + 5 * i) % 11) - 0.5);
  }
  return msg;
}

int run(int argc, char** argv) {
  const trpo_ros::Task task = trpo_ros::makeTask("hopper");
  const trpo_ros::PolicyFileContents contents = benchPolicy(task);
  const std::string id = std::to_string(getpid());
  TemporaryFile policy_file{"/tmp/trpo_bench_controller_" + id + ".trpo"};
  trpo_ros::savePolicyFile(policy_file.path, contents);

  // In-process inference: what the node computes per joint state.
  double inference_us = 0.0;
  {
    trpo_ros::StochasticPolicy policy = trpo_ros::makePolicy(contents);
    const sensor_msgs::JointState state = jointState(task.observationJoints(), 0);
    const trpo_ros::JointBinding binding = task.bind(state.name);
    const auto n = static_cast<Eigen::Index>(state.name.size());
    Eigen::VectorXd observation(task.observationSize()), action(task.controlSize());
    double checksum = 0.0;
    std::vector<double> samples;
    for (int round = 0; round < 7; ++round) {
      const auto start = Clock::now();
      for (int i = 0; i < kInferenceCalls; ++i) {
        task.observe(binding, Eigen::Map<const Eigen::VectorXd>(state.position.data(), n),
                     Eigen::Map<const Eigen::VectorXd>(state.velocity.data(), n), observation);
        observation(0) += 1e-9 * i;  // a different input each call
        policy.meanAction(observation, action);
        checksum += action(0);
      }
      samples.push_back(micros(Clock::now() - start) / kInferenceCalls);
    }
    inference_us = percentile(samples, 0.5);
    std::printf("inference (observation + 64-64 mean action), in-process: %.2f us per call "
                "(median of 7 x %d calls; checksum %.3g)\n",
                inference_us, kInferenceCalls, checksum);
  }

  // A master: the one at ROS_MASTER_URI, or one started here.
  const char* uri_env = std::getenv("ROS_MASTER_URI");
  const std::string uri = uri_env != nullptr ? uri_env : "http://localhost:11311";
  setenv("ROS_MASTER_URI", uri.c_str(), 1);
  if (std::getenv("ROS_HOSTNAME") == nullptr && std::getenv("ROS_IP") == nullptr) {
    setenv("ROS_HOSTNAME", "localhost", 1);
  }
  std::string host, port;
  parseMasterUri(uri, &host, &port);
  std::unique_ptr<Child> master;
  if (!accepts(host, port)) {
    std::printf("starting a rosmaster on port %s\n", port.c_str());
    master = std::make_unique<Child>("rosmaster", std::vector<std::string>{
                                                      "/usr/bin/rosmaster", "--core", "-p", port});
    for (int i = 0; i < 200 && !accepts(host, port); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!accepts(host, port)) throw std::runtime_error("rosmaster did not start on port " + port);
  } else {
    std::printf("using the running master at %s\n", uri.c_str());
  }

  ros::init(argc, argv, "bench_controller_client_" + id, ros::init_options::NoSigintHandler);
  ros::NodeHandle node;
  const std::vector<std::string> joints = task.requiredJoints();

  // One path to a policy node: its topics and the answers' arrival times. The arrival
  // is timed in the thread that delivers the command (inline queue).
  trpo_ros::InlineCallbackQueue arrival_queue;
  struct Path {
    std::string label;
    ros::Publisher states;
    ros::Subscriber commands;
    std::mutex mutex;
    std::condition_variable arrived;
    int answers = 0;
    Clock::time_point received;
    std::vector<double> latencies;
    int lost = 0;
  };
  auto connect = [&](Path* path, const std::string& ns, const std::function<bool()>& alive) {
    path->states = node.advertise<sensor_msgs::JointState>(ns + "/joint_states", 1);
    ros::SubscribeOptions options;
    options.initByFullCallbackType<const std_msgs::Float64MultiArray::ConstPtr&>(
        ns + "/command", 1, [path](const std_msgs::Float64MultiArray::ConstPtr&) {
          const Clock::time_point now = Clock::now();
          {
            std::lock_guard<std::mutex> lock(path->mutex);
            path->received = now;
            ++path->answers;
          }
          path->arrived.notify_one();
        });
    options.transport_hints = ros::TransportHints().tcpNoDelay();
    options.callback_queue = &arrival_queue;
    options.allow_concurrent_callbacks = true;
    path->commands = node.subscribe(options);
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while ((path->states.getNumSubscribers() == 0 || path->commands.getNumPublishers() == 0) &&
           Clock::now() < deadline) {
      if (!alive()) throw std::runtime_error("the policy node exited at start");
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.01));
    }
    if (path->states.getNumSubscribers() == 0 || path->commands.getNumPublishers() == 0) {
      throw std::runtime_error("the policy node of " + path->label +
                               " did not connect within 30 s");
    }
  };
  // Round trips on the paths in turn (one trip on each, then again), so that every path
  // sees the same machine load over the same seconds: a side-by-side comparison.
  auto roundTrips = [&](const std::vector<Path*>& paths) {
    double stamp = 1.0;
    for (int k = 0; k < kWarmup + kRoundTrips; ++k) {
      stamp += 1.0;  // past the next control instant: every state is answered
      for (Path* path : paths) {
        auto msg = boost::make_shared<sensor_msgs::JointState>(jointState(joints, k));
        msg->header.stamp = ros::Time(stamp);
        std::unique_lock<std::mutex> lock(path->mutex);
        const int before = path->answers;
        lock.unlock();
        const Clock::time_point sent = Clock::now();
        path->states.publish(msg);
        lock.lock();
        // The arrival time is taken where the command arrives; this wait's wake-up is
        // not part of it.
        if (!path->arrived.wait_for(lock, std::chrono::milliseconds(500),
                                    [&] { return path->answers != before; })) {
          ++path->lost;
          continue;
        }
        if (k >= kWarmup) path->latencies.push_back(micros(path->received - sent));
        lock.unlock();
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
    for (Path* path : paths) {
      if (path->latencies.empty()) throw std::runtime_error("no command arrived on " + path->label);
      const std::vector<double>& l = path->latencies;
      std::printf("%-40s %zu round trips after %d warm-up, %d unanswered: p50 %7.1f us, p90 "
                  "%7.1f us, p99 %7.1f us, max %8.1f us\n",
                  path->label.c_str(), l.size(), kWarmup, path->lost, percentile(l, 0.5),
                  percentile(l, 0.9), percentile(l, 0.99), percentile(l, 1.0));
    }
    std::fflush(stdout);
  };
  const std::string node_params[] = {"_task_directory:=" TRPO_SOURCE_DIR "/config/tasks",
                                     "_watchdog_timeout:=1000.0"};
  // TCP: a policy_node process under its own name and topics.
  auto startNode = [&](const std::string& name, bool inline_states, int realtime_priority) {
    const std::string ns = "/" + name;
    return std::make_unique<Child>(
        "policy_node",
        std::vector<std::string>{
            executableDirectory() + "/policy_node", "__name:=" + name,
            "_policy:=" + policy_file.path, node_params[0], node_params[1],
            std::string("_inline_joint_states:=") + (inline_states ? "true" : "false"),
            "_realtime_priority:=" + std::to_string(realtime_priority),
            "joint_states:=" + ns + "/joint_states", "command:=" + ns + "/command",
            "policy:=" + ns + "/policy"});
  };
  // Nodelet: trpo_ros/PolicyNodelet in this process, as a nodelet manager loads it. Its
  // INFO lines would interleave with the results.
  if (ros::console::set_logger_level(ROSCONSOLE_DEFAULT_NAME ".controller",
                                     ros::console::levels::Warn)) {
    ros::console::notifyLoggerLevelsChanged();
  }
  nodelet::Loader loader(false);
  auto loadNodelet = [&](const std::string& name, bool inline_states) {
    const std::string ns = "/" + name;
    ros::param::set(ns + "/policy", policy_file.path);
    ros::param::set(ns + "/task_directory", std::string(TRPO_SOURCE_DIR "/config/tasks"));
    ros::param::set(ns + "/watchdog_timeout", 1000.0);
    ros::param::set(ns + "/inline_joint_states", inline_states);
    nodelet::M_string remappings = {{"/joint_states", ns + "/joint_states"},
                                    {"/command", ns + "/command"},
                                    {"/policy", ns + "/policy"}};
    if (!loader.load(ns, "trpo_ros/PolicyNodelet", remappings, nodelet::V_string())) {
      throw std::runtime_error("cannot load nodelet trpo_ros/PolicyNodelet");
    }
  };

  double load[3] = {0.0, 0.0, 0.0};
  if (getloadavg(load, 3) == 3) {
    std::printf("machine load average %.2f %.2f %.2f on %u cores (the tail is scheduling: on "
                "a busy machine each thread wake-up of a round trip may wait)\n",
                load[0], load[1], load[2], std::thread::hardware_concurrency());
  }
  std::printf("each pair of lines below was measured interleaved (one trip on each in turn)\n");
  Path nodelet_inline, nodelet_queued, tcp_inline, tcp_queued;
  nodelet_inline.label = "nodelet, inline joint states (default):";
  nodelet_queued.label = "nodelet, queued joint states:";
  tcp_inline.label = "TCP, inline joint states (default):";
  tcp_queued.label = "TCP, queued joint states:";
  {
    const std::string a = "/bench_controller_nodelet_" + id, b = a + "_queued";
    loadNodelet(a.substr(1), true);
    loadNodelet(b.substr(1), false);
    connect(&nodelet_inline, a, [] { return true; });
    connect(&nodelet_queued, b, [] { return true; });
    roundTrips({&nodelet_inline, &nodelet_queued});
    loader.clear();
    ros::param::del(a);
    ros::param::del(b);
  }
  {
    const std::string a = "bench_controller_" + id, b = a + "_queued";
    const auto node_a = startNode(a, true, 0);
    const auto node_b = startNode(b, false, 0);
    connect(&tcp_inline, "/" + a, [&] { return node_a->running(); });
    connect(&tcp_queued, "/" + b, [&] { return node_b->running(); });
    roundTrips({&tcp_inline, &tcp_queued});
  }
  // The same with the node's and this client's threads at SCHED_FIFO 50, as a
  // controller is deployed next to other work (policy_node ~realtime_priority).
  const std::string realtime_error = trpo_ros::setRealtimePriority(50);
  if (realtime_error.empty()) {
    Path realtime;
    realtime.label = "TCP, inline, SCHED_FIFO 50:";
    const std::string name = "bench_controller_rt_" + id;
    const auto node_rt = startNode(name, true, 50);
    connect(&realtime, "/" + name, [&] { return node_rt->running(); });
    roundTrips({&realtime});
  } else {
    std::printf("SCHED_FIFO: not measured (%s)\n", realtime_error.c_str());
  }
  // Load again: the numbers above are only comparable on a machine that stayed as quiet.
  if (getloadavg(load, 3) == 3) std::printf("machine load average now %.2f\n", load[0]);
  ros::shutdown();

  const double p50 = percentile(tcp_inline.latencies, 0.5);  // the default node
  const double p99 = percentile(tcp_inline.latencies, 0.99);
  const double nodelet_p50 = percentile(nodelet_inline.latencies, 0.5);
  const double nodelet_p99 = percentile(nodelet_inline.latencies, 0.99);
  const double queued_p99 = percentile(tcp_queued.latencies, 0.99);
  const double nodelet_queued_p99 = percentile(nodelet_queued.latencies, 0.99);
  std::printf("inference is %.1f%% of the TCP median round trip, %.1f%% of the nodelet's\n",
              100.0 * inference_us / p50, 100.0 * inference_us / nodelet_p50);
  std::printf("side by side, p99: TCP / nodelet %.1fx; queued / inline: TCP %.2fx, nodelet %.2fx\n",
              p99 / nodelet_p99, queued_p99 / p99, nodelet_queued_p99 / nodelet_p99);
  std::printf("targets: nodelet p99 < 100 us: %s; TCP p99 < 1000 us: %s\n",
              nodelet_p99 < 100.0 ? "met" : "NOT met", p99 < 1000.0 ? "met" : "NOT met");
  std::printf("BENCH controller p50_us=%.1f p99_us=%.1f nodelet_p50_us=%.1f nodelet_p99_us=%.1f "
              "queued_p99_us=%.1f nodelet_queued_p99_us=%.1f tcp_over_nodelet_p99=%.1f "
              "inference_us=%.2f\n",
              p50, p99, nodelet_p50, nodelet_p99, queued_p99, nodelet_queued_p99,
              p99 / nodelet_p99, inference_us);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "bench controller: %s\n", error.what());
    return 1;
  }
}
