// learner_node with ~auto and no rollout worker: each iteration fails after ~timeout
// (2 s here); after ~max_failed_iterations (2) in a row it logs why and exits with
// status 1 within a bounded time; its last /diagnostics status is an ERROR saying so.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

namespace trpo_ros {
namespace {

std::string executableDirectory() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().string();
}

TEST(LearnerGivesUp, StopsAfterMaxFailedIterationsWithTheReason) {
  const std::string id = std::to_string(::getpid());
  const std::string output = "/tmp/trpo_learner_gives_up_" + id;
  const std::string log = output + ".log";
  ros::NodeHandle node;
  std::vector<diagnostic_msgs::DiagnosticStatus> statuses;
  ros::Subscriber diagnostics = node.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
        for (const auto& status : msg->status) {
          if (status.name == "gives_up_learner: training") statuses.push_back(status);
        }
      });

  const std::vector<std::string> args = {
      executableDirectory() + "/learner_node", "__name:=gives_up_learner", "_task:=cartpole",
      "_auto:=true", "_timeout:=2.0",
      "_max_failed_iterations:=2", "_output:=" + output,
      "trajectories:=/gives_up_learner/trajectories"};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  std::fflush(nullptr);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  // 2 failures x 2 s, plus start-up and shut-down: far less than 60 s even when loaded.
  int status = 0;
  bool exited = false;
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    ros::spinOnce();
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    ros::WallDuration(0.05).sleep();
  }
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_TRUE(exited) << "the learner still ran after 60 s:\n" << text.str();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << "status " << status << "\n"
                                                             << text.str();
  EXPECT_GE(seconds, 4.0) << "two attempts of ~timeout 2 s each";
  const std::string& out = text.str();
  EXPECT_NE(out.find("giving up training: 2 consecutive iterations failed "
                     "(~max_failed_iterations 2); the last: no experience arrived"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("Start rollout nodes for task cartpole"), std::string::npos) << out;
  EXPECT_NE(out.find("retrying (failed iteration 1 of at most 2 in a row"), std::string::npos)
      << out;
  // Its diagnostics went from OK (or WARN after the first failure) to ERROR at the end.
  // The last status was sent before the learner exited; it may still be on its way here.
  const auto waited = std::chrono::steady_clock::now();
  while ((statuses.empty() || statuses.back().level != diagnostic_msgs::DiagnosticStatus::ERROR) &&
         std::chrono::steady_clock::now() - waited < std::chrono::seconds(5)) {
    ros::spinOnce();
    ros::WallDuration(0.05).sleep();
  }
  ASSERT_FALSE(statuses.empty());
  EXPECT_EQ(statuses.back().level, diagnostic_msgs::DiagnosticStatus::ERROR);
  EXPECT_NE(statuses.back().message.find("stopped: 2 consecutive iterations failed"),
            std::string::npos)
      << statuses.back().message;
  std::filesystem::remove_all(output);
  std::remove(log.c_str());
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "learner_gives_up_test");
  ros::NodeHandle node;
  return RUN_ALL_TESTS();
}
