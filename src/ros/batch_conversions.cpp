#include "trpo_ros/ros/batch_conversions.h"

#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

namespace trpo_ros {
namespace {

// Largest size accepted for any dimension: far above any robot, far below overflow.
constexpr std::uint64_t kMaxDimension = 1000000;

[[noreturn]] void fail(const std::string& field, const std::string& problem) {
  throw std::invalid_argument("TrajectoryBatch." + field + ": " + problem);
}

void checkLength(const std::string& field, std::size_t actual, std::uint64_t expected) {
  if (actual != expected) {
    std::ostringstream s;
    s << "has " << actual << " values, expected " << expected;
    fail(field, s.str());
  }
}

void checkFinite(const std::string& field, const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      std::ostringstream s;
      s << "value " << i << " is not finite (" << values[i] << ")";
      fail(field, s.str());
    }
  }
}

void checkDimension(const std::string& field, std::uint64_t value, bool allow_zero) {
  if ((!allow_zero && value == 0) || value > kMaxDimension) {
    std::ostringstream s;
    s << "is " << value << ", expected " << (allow_zero ? 0 : 1) << " to " << kMaxDimension;
    fail(field, s.str());
  }
}

// Copies a sample-major array into a rows x cols matrix (column = sample).
Eigen::MatrixXd toMatrix(const std::vector<double>& values, int rows, int cols) {
  return Eigen::Map<const Eigen::MatrixXd>(values.data(), rows, cols);
}

template <typename Matrix>
std::vector<double> toVector(const Matrix& m) {
  return std::vector<double>(m.data(), m.data() + m.size());
}

}  // namespace

trpo_ros::TrajectoryBatch toMsg(const ExperienceBatch& batch, const std::string& worker,
                                const std::string& task) {
  const PathBatch& p = batch.paths;
  const VineBatch& v = batch.vine;
  trpo_ros::TrajectoryBatch msg;
  msg.policy_version = batch.policy_version;
  msg.worker = worker;
  msg.task = task;
  msg.observation_size = static_cast<std::uint32_t>(p.observations.rows());
  msg.action_size = static_cast<std::uint32_t>(p.actions.rows());
  msg.distribution_size = static_cast<std::uint32_t>(p.distributions.rows());
  msg.simulator_steps = p.simulator_steps;

  msg.num_steps = static_cast<std::uint32_t>(p.numSteps());
  msg.observations = toVector(p.observations);
  msg.actions = toVector(p.actions);
  msg.rewards = toVector(p.rewards);
  msg.distributions = toVector(p.distributions);
  msg.segment_ends.assign(p.segment_ends.begin(), p.segment_ends.end());
  msg.segment_terminal.assign(p.segment_terminal.begin(), p.segment_terminal.end());
  msg.final_observations = toVector(p.final_observations);
  msg.episode_returns = p.episode_returns;

  if (v.numStates() > 0) {
    msg.vine_states = static_cast<std::uint32_t>(v.numStates());
    msg.vine_actions_per_state = static_cast<std::uint32_t>(v.actions_per_state);
    msg.vine_observations = toVector(v.observations);
    msg.vine_actions = toVector(v.actions);
    msg.vine_distributions = toVector(v.distributions);
    msg.vine_q = toVector(v.q);
  }
  return msg;
}

ExperienceBatch fromMsg(const trpo_ros::TrajectoryBatch& msg) {
  checkDimension("observation_size", msg.observation_size, false);
  checkDimension("action_size", msg.action_size, false);
  checkDimension("distribution_size", msg.distribution_size, false);
  checkDimension("num_steps", msg.num_steps, true);
  const std::uint64_t obs = msg.observation_size;
  const std::uint64_t act = msg.action_size;
  const std::uint64_t dist = msg.distribution_size;
  const std::uint64_t n = msg.num_steps;

  checkLength("observations", msg.observations.size(), n * obs);
  checkLength("actions", msg.actions.size(), n * act);
  checkLength("rewards", msg.rewards.size(), n);
  checkLength("distributions", msg.distributions.size(), n * dist);
  const std::uint64_t segments = msg.segment_ends.size();
  checkLength("segment_terminal", msg.segment_terminal.size(), segments);
  checkLength("final_observations", msg.final_observations.size(), segments * obs);
  std::uint32_t previous_end = 0;
  for (std::size_t i = 0; i < msg.segment_ends.size(); ++i) {
    if (msg.segment_ends[i] <= previous_end || msg.segment_ends[i] > n) {
      std::ostringstream s;
      s << "end " << i << " is " << msg.segment_ends[i] << ", expected more than "
        << previous_end << " and at most num_steps " << n;
      fail("segment_ends", s.str());
    }
    previous_end = msg.segment_ends[i];
  }
  if (previous_end != n) {
    std::ostringstream s;
    s << "last end is " << previous_end << ", expected num_steps " << n;
    fail("segment_ends", s.str());
  }
  for (std::size_t i = 0; i < msg.segment_terminal.size(); ++i) {
    if (msg.segment_terminal[i] > 1) fail("segment_terminal", "flags must be 0 or 1");
  }
  checkFinite("observations", msg.observations);
  checkFinite("actions", msg.actions);
  checkFinite("rewards", msg.rewards);
  checkFinite("distributions", msg.distributions);
  checkFinite("final_observations", msg.final_observations);
  checkFinite("episode_returns", msg.episode_returns);

  checkDimension("vine_states", msg.vine_states, true);
  const std::uint64_t states = msg.vine_states;
  const std::uint64_t k = msg.vine_actions_per_state;
  if (states > 0) checkDimension("vine_actions_per_state", k, false);
  checkLength("vine_observations", msg.vine_observations.size(), states * obs);
  checkLength("vine_actions", msg.vine_actions.size(), states * k * act);
  checkLength("vine_distributions", msg.vine_distributions.size(), states * dist);
  checkLength("vine_q", msg.vine_q.size(), states * k);
  checkFinite("vine_observations", msg.vine_observations);
  checkFinite("vine_actions", msg.vine_actions);
  checkFinite("vine_distributions", msg.vine_distributions);
  checkFinite("vine_q", msg.vine_q);

  const int ni = static_cast<int>(n);
  ExperienceBatch batch;
  batch.policy_version = msg.policy_version;
  batch.worker = msg.worker;
  PathBatch& p = batch.paths;
  p.observations = toMatrix(msg.observations, static_cast<int>(obs), ni);
  p.actions = toMatrix(msg.actions, static_cast<int>(act), ni);
  p.rewards = Eigen::Map<const Eigen::VectorXd>(msg.rewards.data(), ni);
  p.distributions = toMatrix(msg.distributions, static_cast<int>(dist), ni);
  p.segment_ends.assign(msg.segment_ends.begin(), msg.segment_ends.end());
  p.segment_terminal.assign(msg.segment_terminal.begin(), msg.segment_terminal.end());
  p.final_observations =
      toMatrix(msg.final_observations, static_cast<int>(obs), static_cast<int>(segments));
  p.episode_returns = msg.episode_returns;
  p.simulator_steps = msg.simulator_steps;

  VineBatch& v = batch.vine;
  const int si = static_cast<int>(states);
  const int ki = static_cast<int>(k);
  v.actions_per_state = states > 0 ? ki : 0;
  v.observations = toMatrix(msg.vine_observations, static_cast<int>(obs), si);
  v.actions = toMatrix(msg.vine_actions, static_cast<int>(act), si * (states > 0 ? ki : 0));
  v.distributions = toMatrix(msg.vine_distributions, static_cast<int>(dist), si);
  v.q = Eigen::Map<const Eigen::VectorXd>(msg.vine_q.data(), si * (states > 0 ? ki : 0));
  return batch;
}

void checkShape(const trpo_ros::TrajectoryBatch& msg, const BatchShape& expected) {
  const auto mismatch = [&](const std::string& field, std::uint32_t actual, int wanted) {
    if (static_cast<std::int64_t>(actual) != wanted) {
      std::ostringstream s;
      s << "is " << actual << ", the learner's policy needs " << wanted;
      fail(field, s.str());
    }
  };
  mismatch("observation_size", msg.observation_size, expected.observation_size);
  mismatch("action_size", msg.action_size, expected.action_size);
  mismatch("distribution_size", msg.distribution_size, expected.distribution_size);
}

}  // namespace trpo_ros
