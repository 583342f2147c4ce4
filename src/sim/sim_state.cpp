#include "trpo_ros/sim/sim_state.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace trpo_ros {

void checkFiniteEntries(const char* field, const std::vector<double>& values) {
  if (!std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); })) {
    throw std::invalid_argument(std::string("SimState.") + field + ": non-finite entry");
  }
}

}  // namespace trpo_ros
