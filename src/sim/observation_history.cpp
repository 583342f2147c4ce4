#include "trpo_ros/sim/observation_history.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "trpo_ros/sim/sim_state.h"

namespace trpo_ros {

ObservationHistory::ObservationHistory(const Task& task)
    : last_command_(Eigen::VectorXd::Zero(task.controlSize())),
      command_before_(Eigen::VectorXd::Zero(task.controlSize())),
      observation_size_(task.observationSize()) {
  const std::vector<ObservationEntry>& entries = task.observation;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const ObservationEntry& entry = entries[i];
    if (entry.lag == 0) {
      if (entry.quantity == Quantity::kLastAction) {
        last_action_entries_.push_back(static_cast<int>(i));
        last_action_component_.push_back(entry.component);
        last_action_clip_.push_back(entry.clip);
      }
      continue;
    }
    // The entry's lag-0 twin: same file entry (key), quantity, name and component.
    const auto twin = std::find_if(entries.begin(), entries.end(), [&](const ObservationEntry& e) {
      return e.lag == 0 && e.key == entry.key && e.quantity == entry.quantity &&
             e.name == entry.name && e.component == entry.component;
    });
    if (twin == entries.end()) {
      throw std::invalid_argument("task '" + task.name + "': observation entry " + std::to_string(i) +
                                  " (" + entry.key + ", lag " + std::to_string(entry.lag) +
                                  ") has no current (lag 0) entry");
    }
    const int source = static_cast<int>(twin - entries.begin());
    auto slot = std::find(sources_.begin(), sources_.end(), source);
    if (slot == sources_.end()) slot = sources_.insert(sources_.end(), source);
    lagged_entries_.push_back(static_cast<int>(i));
    lagged_source_.push_back(static_cast<int>(slot - sources_.begin()));
    lagged_lag_.push_back(entry.lag);
    depth_ = std::max(depth_, entry.lag);
  }
  active_ = depth_ > 0 || !last_action_entries_.empty();
  past_ = Eigen::MatrixXd::Zero(frameSize(), depth_ > 0 ? depth_ + 1 : 0);
}

void ObservationHistory::clear() {
  started_ = false;
  started_before_ = false;
  head_ = 0;
  last_command_.setZero();
  command_before_.setZero();
}

void ObservationHistory::complete(Eigen::Ref<Eigen::VectorXd> observation) {
  if (observation.size() != observation_size_) {
    throw std::invalid_argument("ObservationHistory: observation has " +
                                std::to_string(observation.size()) + " entries, expected " +
                                std::to_string(observation_size_));
  }
  command_before_ = last_command_;
  started_before_ = started_;
  for (std::size_t k = 0; k < last_action_entries_.size(); ++k) {
    const double clip = last_action_clip_[k];
    observation[last_action_entries_[k]] = std::clamp(last_command_[last_action_component_[k]], -clip, clip);
  }
  if (depth_ == 0) return;
  if (!started_) {
    // Padding: the first observation is every past one.
    for (int s = 0; s < frameSize(); ++s) past_.row(s).setConstant(observation[sources_[static_cast<std::size_t>(s)]]);
    started_ = true;
  }
  const int columns = depth_ + 1;
  for (std::size_t k = 0; k < lagged_entries_.size(); ++k) {
    const int column = (head_ + lagged_lag_[k] - 1) % columns;
    observation[lagged_entries_[k]] = past_(lagged_source_[k], column);
  }
  head_ = (head_ + columns - 1) % columns;
  for (int s = 0; s < frameSize(); ++s) past_(s, head_) = observation[sources_[static_cast<std::size_t>(s)]];
}

void ObservationHistory::repeat(Eigen::Ref<Eigen::VectorXd> observation) {
  last_command_ = command_before_;
  if (depth_ > 0) {
    // Back to the ring before the last complete(): its newest column leaves, the spare
    // column (the oldest frame it had) is whole again.
    head_ = (head_ + 1) % (depth_ + 1);
    started_ = started_before_;
  }
  complete(observation);
}

void ObservationHistory::setLastCommand(const Eigen::Ref<const Eigen::VectorXd>& command) {
  if (command.size() != last_command_.size()) {
    throw std::invalid_argument("ObservationHistory: command has " + std::to_string(command.size()) +
                                " entries, expected " + std::to_string(last_command_.size()));
  }
  last_command_ = command;
}

void ObservationHistory::saveState(std::vector<double>* past, std::vector<double>* last_command) const {
  past->clear();
  if (started_) {
    for (int k = 0; k < depth_; ++k) {
      const int column = (head_ + k) % (depth_ + 1);
      for (int s = 0; s < frameSize(); ++s) past->push_back(past_(s, column));
    }
  }
  if (active_) {
    last_command->assign(last_command_.data(), last_command_.data() + last_command_.size());
  } else {
    last_command->clear();
  }
}

void ObservationHistory::restoreState(const std::vector<double>& past,
                                      const std::vector<double>& last_command) {
  const std::size_t frames = static_cast<std::size_t>(depth_) * static_cast<std::size_t>(frameSize());
  if (past.size() != frames && !past.empty()) {
    throw std::invalid_argument("SimState.observation_history: " + std::to_string(past.size()) +
                                " values, the task remembers " + std::to_string(depth_) + " x " +
                                std::to_string(frameSize()) + " (or none before the first observation)");
  }
  const std::size_t commands = active_ ? static_cast<std::size_t>(last_command_.size()) : 0;
  if (last_command.size() != commands) {
    throw std::invalid_argument("SimState.last_action: " + std::to_string(last_command.size()) +
                                " values, expected " + std::to_string(commands));
  }
  checkFiniteEntries("observation_history", past);
  checkFiniteEntries("last_action", last_command);
  started_ = !past.empty() && depth_ > 0;
  head_ = 0;
  for (int k = 0; started_ && k < depth_; ++k) {
    for (int s = 0; s < frameSize(); ++s) {
      past_(s, k) = past[static_cast<std::size_t>(k) * static_cast<std::size_t>(frameSize()) + static_cast<std::size_t>(s)];
    }
  }
  for (std::size_t a = 0; a < commands; ++a) last_command_[static_cast<Eigen::Index>(a)] = last_command[a];
  command_before_ = last_command_;
  started_before_ = started_;
}

}  // namespace trpo_ros
