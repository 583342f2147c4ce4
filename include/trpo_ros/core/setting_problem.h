#pragma once
/// @file setting_problem.h
/// The message of a setting out of its range, "RULE, got VALUE" (trpoSettingsProblem,
/// valueFunctionSettingsProblem, trainerSettingsProblem).

#include <sstream>
#include <string>

namespace trpo_ros {

inline std::string settingProblem(const std::string& rule, double value) {
  std::ostringstream text;
  text << rule << ", got " << value;
  return text.str();
}

}  // namespace trpo_ros
