#pragma once
/// @file command_line.h
/// Command lines of the C++ tools and benchmarks, through boost::program_options (Debian's
/// libboost-program-options-dev): each option declared once with its type and default.
/// An unknown option, a missing value, a value that is not of the option's type
/// ("the argument ('1x') for option '--iterations' is invalid") or out of its range is
/// a BadArguments naming the option and the value; -h/--help prints the usage.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "tool_main.h"

namespace trpo_ros {
namespace tools {

namespace po = boost::program_options;

/// Parses `argv` against `options` (-h/--help is added: it prints `usage` and the
/// options, and exits 0). No positional arguments.
/// @throws BadArguments with the parser's message.
inline po::variables_map parseCommandLine(int argc, char** argv, po::options_description options,
                                          const std::string& usage) {
  options.add_options()("help,h", "print this help");
  po::variables_map values;
  try {
    // Options are spelt out: no abbreviations ("--iter" is not "--iterations").
    const int style = po::command_line_style::default_style & ~po::command_line_style::allow_guessing;
    po::store(po::command_line_parser(argc, argv).options(options).style(style).run(), values);
    if (values.count("help")) {
      std::cout << usage << options;
      std::exit(0);
    }
    po::notify(values);
  } catch (const po::error& error) {
    throw BadArguments(error.what());
  }
  return values;
}

/// The benchmarks' frame: runs `parse`, and on BadArguments prints
/// "<program>: <problem>" and `usage` to stderr and exits 2.
template <typename Parse>
void parseOrExit(const char* program, const std::string& usage, Parse&& parse) {
  try {
    parse();
  } catch (const BadArguments& error) {
    std::cerr << program << ": " << error.what() << "\n" << usage;
    std::exit(2);
  }
}

/// @throws BadArguments "<option> must be >= <minimum>, got <value>".
template <typename T>
void requireAtLeast(const char* option, T value, T minimum) {
  if (!(value >= minimum)) {
    std::ostringstream message;
    message << option << " must be >= " << minimum << ", got " << value;
    throw BadArguments(message.str());
  }
}

/// @throws BadArguments "<option> must be a finite number > 0, got <value>".
inline void requirePositive(const char* option, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    std::ostringstream message;
    message << option << " must be a finite number > 0, got " << value;
    throw BadArguments(message.str());
  }
}

/// "2048,25000" as integers, each >= `minimum` ("" is the empty list).
/// @throws BadArguments naming the option and the entry that is not such an integer.
inline std::vector<int> parseIntList(const char* option, const std::string& text, int minimum) {
  std::vector<int> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const long value = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || value < minimum || value > 1000000000L) {
      throw BadArguments(std::string(option) + " needs integers >= " + std::to_string(minimum) +
                         " separated by commas; '" + item + "' in '" + text + "' is not one");
    }
    values.push_back(static_cast<int>(value));
  }
  return values;
}

}  // namespace tools
}  // namespace trpo_ros
