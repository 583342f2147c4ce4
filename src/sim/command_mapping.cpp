#include "trpo_ros/sim/command_mapping.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace trpo_ros {
namespace {

void checkSize(Eigen::Index size, Eigen::Index expected, const char* what) {
  if (size != expected) {
    throw std::invalid_argument(std::string("CommandMapping: ") + what + " has " +
                                std::to_string(size) + " entries, expected " +
                                std::to_string(expected));
  }
}

}  // namespace

double CommandMapping::command(Eigen::Index a, double control) const {
  return offset[a] + scale[a] * std::clamp(control, low[a], high[a]);
}

void CommandMapping::toCommand(const Eigen::Ref<const Eigen::VectorXd>& control,
                               Eigen::VectorXd* command) const {
  checkSize(control.size(), size(), "the control");
  command->resize(size());
  for (Eigen::Index a = 0; a < size(); ++a) (*command)[a] = this->command(a, control[a]);
}

void CommandMapping::toControl(const Eigen::Ref<const Eigen::VectorXd>& command,
                               Eigen::VectorXd* control) const {
  checkSize(command.size(), size(), "the command");
  *control = (command - offset).cwiseQuotient(scale);
}

CommandMapping positionMapping(const std::vector<PdGains>& pd) {
  const auto n = static_cast<Eigen::Index>(pd.size());
  CommandMapping m{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd::Constant(n, -1.0),
                   Eigen::VectorXd::Constant(n, 1.0)};
  for (Eigen::Index a = 0; a < n; ++a) {
    const PdGains& gains = pd[static_cast<std::size_t>(a)];
    if (!std::isfinite(gains.scale) || gains.scale == 0.0) {
      throw std::invalid_argument("PD actuator " + std::to_string(a) + " has scale " +
                                  std::to_string(gains.scale) + ": no target range");
    }
    m.offset[a] = gains.default_position;
    m.scale[a] = gains.scale;
  }
  return m;
}

}  // namespace trpo_ros
