#pragma once
/// @file tool_main.h
/// The frame of the command-line tools in this folder: exit 2 with the usage on bad
/// arguments (before anything runs), 1 with the message on a failure during the run.

#include <exception>
#include <iostream>
#include <stdexcept>

namespace trpo_ros {
namespace tools {

/// Thrown while parsing the command line: main prints the usage after the message.
struct BadArguments : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// run() returns the exit status; its exceptions become the exit statuses above.
template <typename Run>
int toolMain(const char* name, const char* usage, Run&& run) {
  try {
    return run();
  } catch (const BadArguments& error) {
    std::cerr << name << ": " << error.what() << "\n" << usage;
    return 2;
  } catch (const std::exception& error) {
    std::cerr << name << ": " << error.what() << std::endl;
    return 1;
  }
}

}  // namespace tools
}  // namespace trpo_ros
