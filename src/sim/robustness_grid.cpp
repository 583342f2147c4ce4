#include "trpo_ros/sim/robustness_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "trpo_ros/sim/robustness_spec.h"
#include "trpo_ros/sim/task.h"

namespace trpo_ros {
namespace {

// The knobs whose value multiplies a model quantity: > 0; the others are >= 0.
bool isScaleKey(const std::string& key) {
  return key == "mass_scale" || key == "friction_scale" || key == "motor_strength";
}

double parseValue(const std::string& sweep, const std::string& what, const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value)) {
    throw std::invalid_argument("--sweep " + sweep + ": " + what + " '" + text +
                                "' is not a finite number");
  }
  return value;
}

// A value within rounding of the knob's nominal one is the nominal value (0.8:1.2:3's
// middle value is 1.0 however the spacing rounds).
double snapToNominal(const std::string& key, double value) {
  const double nominal = WorldPerturbation().get(key);
  return std::fabs(value - nominal) <= 1e-9 * std::max(1.0, std::fabs(nominal)) ? nominal : value;
}

}  // namespace

const std::vector<std::string>& sweepKeys() {
  static const std::vector<std::string> keys = {"mass_scale",   "friction_scale",
                                                "motor_strength", "action_delay",
                                                "observation_noise", "push"};
  return keys;
}

double knobMaximum(const std::string& key) {
  if (key == "action_delay") return kMaxRobotDelaySeconds;
  if (key == "push") return kMaxPushSpeed;
  WorldPerturbation().get(key);  // refuses an unknown key
  return kMaxRobotScale;         // a scale, a noise level
}

double WorldPerturbation::get(const std::string& key) const {
  if (key == "mass_scale") return mass_scale;
  if (key == "friction_scale") return friction_scale;
  if (key == "motor_strength") return motor_strength;
  if (key == "action_delay") return action_delay;
  if (key == "observation_noise") return observation_noise;
  if (key == "push") return push;
  throw std::invalid_argument("unknown sweep key '" + key + "'; known: " + joinNames(sweepKeys()));
}

void WorldPerturbation::set(const std::string& key, double value) {
  if (key == "mass_scale") {
    mass_scale = value;
  } else if (key == "friction_scale") {
    friction_scale = value;
  } else if (key == "motor_strength") {
    motor_strength = value;
  } else if (key == "action_delay") {
    action_delay = value;
  } else if (key == "observation_noise") {
    observation_noise = value;
  } else if (key == "push") {
    push = value;
  } else {
    throw std::invalid_argument("unknown sweep key '" + key + "'; known: " +
                                joinNames(sweepKeys()));
  }
}

bool WorldPerturbation::operator==(const WorldPerturbation& o) const {
  return mass_scale == o.mass_scale && friction_scale == o.friction_scale &&
         motor_strength == o.motor_strength && action_delay == o.action_delay &&
         observation_noise == o.observation_noise && push == o.push;
}

std::vector<double> Sweep::values() const {
  std::vector<double> out(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    out[static_cast<std::size_t>(i)] =
        points == 1 ? low : low + (high - low) * static_cast<double>(i) / (points - 1);
  }
  if (points > 1) out.back() = high;
  return out;
}

Sweep parseSweep(const std::string& text) {
  const auto equals = text.find('=');
  if (equals == std::string::npos || equals == 0) {
    throw std::invalid_argument("--sweep needs KEY=LOW:HIGH:N, got '" + text + "'; KEY: " +
                                joinNames(sweepKeys()));
  }
  Sweep sweep;
  sweep.key = text.substr(0, equals);
  const std::vector<std::string>& keys = sweepKeys();
  if (std::find(keys.begin(), keys.end(), sweep.key) == keys.end()) {
    throw std::invalid_argument("--sweep " + text + ": unknown key '" + sweep.key +
                                "'; known: " + joinNames(keys));
  }
  const std::string range = text.substr(equals + 1);
  const auto first = range.find(':');
  const auto second = first == std::string::npos ? first : range.find(':', first + 1);
  if (second == std::string::npos || range.find(':', second + 1) != std::string::npos) {
    throw std::invalid_argument("--sweep " + text + ": needs LOW:HIGH:N after '" + sweep.key +
                                "='");
  }
  sweep.low = parseValue(text, "LOW", range.substr(0, first));
  sweep.high = parseValue(text, "HIGH", range.substr(first + 1, second - first - 1));
  const double points = parseValue(text, "N", range.substr(second + 1));
  if (points < 1 || points != std::floor(points) || points > 1e6) {
    throw std::invalid_argument("--sweep " + text + ": N must be an integer >= 1");
  }
  sweep.points = static_cast<int>(points);
  if (sweep.low > sweep.high) {
    throw std::invalid_argument("--sweep " + text + ": LOW > HIGH");
  }
  if (sweep.points == 1 && sweep.low != sweep.high) {
    throw std::invalid_argument("--sweep " + text + ": N = 1 needs LOW = HIGH");
  }
  if (isScaleKey(sweep.key) ? sweep.low <= 0.0 : sweep.low < 0.0) {
    throw std::invalid_argument("--sweep " + text + ": " + sweep.key + " must be " +
                                (isScaleKey(sweep.key) ? "> 0 (a scale)" : ">= 0"));
  }
  if (sweep.high > knobMaximum(sweep.key)) {
    std::ostringstream message;
    message << "--sweep " << text << ": " << sweep.key << " must be at most "
            << knobMaximum(sweep.key) << (sweep.key == "action_delay" ? " s" : "")
            << "; past it the world is no robot's";
    throw std::invalid_argument(message.str());
  }
  return sweep;
}

std::vector<GridCell> robustnessGrid(const std::vector<Sweep>& sweeps, bool product) {
  if (sweeps.empty()) throw std::invalid_argument("no sweep given (--sweep KEY=LOW:HIGH:N)");
  for (std::size_t i = 0; i < sweeps.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (sweeps[i].key == sweeps[j].key) {
        throw std::invalid_argument("--sweep " + sweeps[i].key + " is given twice");
      }
    }
  }
  std::vector<GridCell> cells = {GridCell{"nominal", WorldPerturbation()}};
  if (!product) {
    for (const Sweep& sweep : sweeps) {
      for (double value : sweep.values()) {
        GridCell cell{sweep.key, WorldPerturbation()};
        cell.world.set(sweep.key, snapToNominal(sweep.key, value));
        if (!cell.world.isNominal()) cells.push_back(cell);
      }
    }
    return cells;
  }
  // Every combination, the last sweep varying fastest.
  std::vector<std::vector<double>> values;
  for (const Sweep& sweep : sweeps) values.push_back(sweep.values());
  std::vector<std::size_t> index(sweeps.size(), 0);
  while (true) {
    GridCell cell{"product", WorldPerturbation()};
    for (std::size_t k = 0; k < sweeps.size(); ++k) {
      cell.world.set(sweeps[k].key, snapToNominal(sweeps[k].key, values[k][index[k]]));
    }
    if (!cell.world.isNominal()) cells.push_back(cell);
    std::size_t k = sweeps.size();
    while (k > 0 && ++index[k - 1] == values[k - 1].size()) index[--k] = 0;
    if (k == 0) return cells;
  }
}

std::size_t worstCell(const std::vector<double>& mean_returns) {
  if (mean_returns.empty()) throw std::invalid_argument("worstCell: no cells");
  return static_cast<std::size_t>(
      std::min_element(mean_returns.begin(), mean_returns.end()) - mean_returns.begin());
}

}  // namespace trpo_ros
