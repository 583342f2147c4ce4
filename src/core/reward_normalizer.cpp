#include "trpo_ros/core/reward_normalizer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "trpo_ros/core/setting_problem.h"

namespace trpo_ros {

std::string rewardNormalizerSettingsProblem(const RewardNormalizerSettings& settings) {
  if (!(settings.gamma >= 0.0 && settings.gamma <= 1.0)) {
    return settingProblem("reward_normalization/gamma must be in [0, 1]", settings.gamma);
  }
  if (!(settings.clip > 0.0 && std::isfinite(settings.clip))) {
    return settingProblem("reward_normalization/clip must be > 0 and finite", settings.clip);
  }
  return "";
}

void RunningMeanStd::update(const Eigen::Ref<const Eigen::VectorXd>& values) {
  const double n = static_cast<double>(values.size());
  const double batch_mean = values.sum() / n;
  const double batch_var = (values.array() - batch_mean).square().sum() / n;
  const double delta = batch_mean - mean;
  const double total = count + n;
  mean += delta * n / total;
  var = (var * count + batch_var * n + delta * delta * count * n / total) / total;
  count = total;
}

RewardNormalizer::RewardNormalizer(const RewardNormalizerSettings& settings)
    : settings_(settings) {
  const std::string problem = rewardNormalizerSettingsProblem(settings);
  if (!problem.empty()) throw std::invalid_argument("RewardNormalizer: " + problem);
}

double RewardNormalizer::scale() const { return std::sqrt(statistics_.var + kEpsilon); }

void RewardNormalizer::normalize(const std::vector<ExperienceBatch>& batches,
                                 std::vector<Eigen::VectorXd>* rewards) {
  // Each worker's steps of this update, in order: (batch, step) and the running return
  // after it. The returns do not depend on the statistics, so they come first.
  struct Step {
    std::size_t batch;
    int index;
    double running_return;
  };
  std::map<std::string, std::vector<Step>> streams;
  std::map<std::string, double> returns = returns_;
  std::vector<std::string> order;  // workers by first appearance: the lockstep's order
  for (std::size_t b = 0; b < batches.size(); ++b) {
    const std::string& worker = batches[b].worker;
    const PathBatch& p = batches[b].paths;
    const std::string where = "RewardNormalizer: batch " + std::to_string(b) + ": ";
    if (worker.empty()) {
      throw std::invalid_argument(where + "names no worker (one running return per worker)");
    }
    const std::size_t segments = p.segment_ends.size();
    const std::size_t ended = p.episode_returns.size();
    if (p.numSteps() > 0 && ended + 1 != segments && ended != segments) {
      throw std::invalid_argument(where + std::to_string(segments) + " segments but " +
                                  std::to_string(ended) +
                                  " episode returns (every segment but the last ends an "
                                  "episode)");
    }
    if (streams.find(worker) == streams.end()) order.push_back(worker);
    std::vector<Step>& stream = streams[worker];
    double& running = returns[worker];  // 0 for a worker not seen before
    int begin = 0;
    for (std::size_t s = 0; s < segments; ++s) {
      const int end = p.segment_ends[s];
      for (int t = begin; t < end; ++t) {
        running = settings_.gamma * running + p.rewards(t);
        stream.push_back({b, t, running});
      }
      const bool episode_ended = s + 1 < segments || ended == segments;
      if (episode_ended) running = 0.0;
      begin = end;
    }
  }

  RunningMeanStd statistics = statistics_;
  std::vector<Eigen::VectorXd> out(batches.size());
  for (std::size_t b = 0; b < batches.size(); ++b) out[b].resize(batches[b].paths.numSteps());
  std::size_t longest = 0;
  for (const auto& entry : streams) longest = std::max(longest, entry.second.size());
  Eigen::VectorXd values(static_cast<Eigen::Index>(order.size()));
  for (std::size_t t = 0; t < longest; ++t) {
    Eigen::Index n = 0;
    for (const std::string& worker : order) {
      const std::vector<Step>& stream = streams[worker];
      if (t < stream.size()) values(n++) = stream[t].running_return;
    }
    statistics.update(values.head(n));
    const double divisor = std::sqrt(statistics.var + kEpsilon);
    for (const std::string& worker : order) {
      const std::vector<Step>& stream = streams[worker];
      if (t >= stream.size()) continue;
      const Step& step = stream[t];
      const double r = batches[step.batch].paths.rewards(step.index) / divisor;
      out[step.batch](step.index) = std::clamp(r, -settings_.clip, settings_.clip);
    }
  }
  if (!std::isfinite(statistics.mean) || !std::isfinite(statistics.var)) {
    throw std::invalid_argument(
        "RewardNormalizer: the rewards make the return statistics non-finite (rewards far "
        "beyond the task's range?)");
  }
  statistics_ = statistics;
  returns_.swap(returns);
  rewards->swap(out);
}

void RewardNormalizer::setState(const RunningMeanStd& statistics,
                                const std::map<std::string, double>& returns) {
  if (!std::isfinite(statistics.mean) || !std::isfinite(statistics.var) ||
      !std::isfinite(statistics.count) || statistics.var < 0.0 || statistics.count <= 0.0) {
    throw std::invalid_argument(
        "RewardNormalizer: return statistics need a finite mean, var >= 0 and count > 0");
  }
  for (const auto& entry : returns) {
    if (!std::isfinite(entry.second)) {
      throw std::invalid_argument("RewardNormalizer: the running return of worker '" +
                                  entry.first + "' is not finite");
    }
  }
  statistics_ = statistics;
  returns_ = returns;
}

}  // namespace trpo_ros
