#include "trpo_ros/core/value_function.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include "trpo_ros/core/column_blocks.h"
#include "trpo_ros/core/setting_problem.h"
#include "trpo_ros/core/splitmix64.h"

namespace trpo_ros {
namespace {

// Keeps the output rescaling finite when every target is equal.
constexpr double kMinTargetStd = 1e-6;
// Most threads one fit may start (a sanity bound on a setting).
constexpr int kMaxFitThreads = 64;
// Columns per forward pass of predict(): 64-unit layers of 128 columns are 64 KiB each.
constexpr Eigen::Index kPredictColumns = 128;

MlpLayout valueLayout(int observation_size, const ValueFunctionSettings& settings) {
  MlpLayout layout;
  layout.input_size = observation_size;
  layout.hidden_sizes = settings.hidden_sizes;
  layout.output_size = 1;
  return layout;
}

void checkSettings(const ValueFunctionSettings& s) {
  const std::string problem = valueFunctionSettingsProblem(s);
  if (!problem.empty()) throw std::invalid_argument("ValueFunctionSettings: " + problem);
}

}  // namespace

std::string valueFunctionSettingsProblem(const ValueFunctionSettings& s) {
  const auto got = settingProblem;
  for (int h : s.hidden_sizes) {
    if (h < 1) return got("hidden_sizes entries must be >= 1", h);
  }
  if (s.epochs < 1) return got("epochs must be >= 1", s.epochs);
  if (s.minibatch_size < 1) return got("minibatch_size must be >= 1", s.minibatch_size);
  if (!(s.learning_rate > 0.0) || !std::isfinite(s.learning_rate)) {
    return got("learning_rate must be > 0", s.learning_rate);
  }
  if (!(s.adam_epsilon > 0.0)) return got("adam_epsilon must be > 0", s.adam_epsilon);
  if (!(s.beta1 >= 0.0 && s.beta1 < 1.0)) return got("beta1 must be in [0, 1)", s.beta1);
  if (!(s.beta2 >= 0.0 && s.beta2 < 1.0)) return got("beta2 must be in [0, 1)", s.beta2);
  if (!std::isfinite(s.output_scale)) return got("output_scale must be finite", s.output_scale);
  if (s.threads < 1 || s.threads > kMaxFitThreads) {
    return got("threads must be in [1, " + std::to_string(kMaxFitThreads) + "]", s.threads);
  }
  return "";
}

ValueFunction::ValueFunction(int observation_size, const ValueFunctionSettings& settings,
                             std::uint64_t seed, WeightInit init)
    : settings_(settings), network_(valueLayout(observation_size, settings)) {
  checkSettings(settings);
  state_.seed = seed;
  network_.initialize(seed, settings.output_scale, &state_.theta, init);
  state_.adam_m.setZero(network_.numParameters());
  state_.adam_v.setZero(network_.numParameters());
  gradient_.setZero(network_.numParameters());
}

void ValueFunction::checkBatch(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                               const Eigen::Ref<const Eigen::VectorXd>& targets,
                               const char* what) const {
  if (observations.rows() != observationSize() || observations.cols() != targets.size()) {
    throw std::invalid_argument(std::string(what) + ": observations are " +
                                std::to_string(observations.rows()) + " x " +
                                std::to_string(observations.cols()) + ", expected " +
                                std::to_string(observationSize()) + " x " +
                                std::to_string(targets.size()) + " (one column per target)");
  }
  if (targets.size() == 0) throw std::invalid_argument(std::string(what) + ": empty batch");
  if (!targets.allFinite()) {
    throw std::invalid_argument(std::string(what) + ": a target is not finite");
  }
}

void ValueFunction::predict(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                            Eigen::VectorXd* values) const {
  if (observations.rows() != observationSize()) {
    throw std::invalid_argument("ValueFunction::predict: observations have " +
                                std::to_string(observations.rows()) + " rows, expected " +
                                std::to_string(observationSize()));
  }
  MlpWorkspace workspace;
  Eigen::MatrixXd outputs;
  predictInto(observations, &workspace, &outputs, values);
}

void ValueFunction::predictInto(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                                MlpWorkspace* workspace, Eigen::MatrixXd* outputs,
                                Eigen::VectorXd* values) const {
  // In chunks of kPredictColumns: the activations stay in the cache and their buffers
  // small (a whole batch's are megabytes, fresh pages to fault in and zero on each call).
  const Eigen::Index n = observations.cols();
  if (values->size() != n) values->resize(n);
  for (Eigen::Index start = 0; start < n; start += kPredictColumns) {
    const Eigen::Index columns = std::min(kPredictColumns, n - start);
    network_.forward(state_.theta, observations.middleCols(start, columns), workspace, outputs);
    values->segment(start, columns) =
        (outputs->row(0).transpose().array() * state_.target_std + state_.target_mean).matrix();
  }
}

double ValueFunction::loss(const Eigen::Ref<const Eigen::VectorXd>& theta,
                           const Eigen::Ref<const Eigen::MatrixXd>& observations,
                           const Eigen::Ref<const Eigen::VectorXd>& targets,
                           Eigen::VectorXd* gradient) const {
  checkBatch(observations, targets, "ValueFunction::loss");
  MlpWorkspace workspace;
  Eigen::MatrixXd residual;
  network_.forward(theta, observations, &workspace, &residual);
  const double n = static_cast<double>(targets.size());
  residual.row(0) -= ((targets.array() - state_.target_mean) / state_.target_std).matrix().transpose();
  const double value = 0.5 * residual.squaredNorm() / n;
  if (gradient) {
    residual /= n;  // dL/df_n = residual_n / N
    network_.vjp(theta, residual, &workspace, gradient);
  }
  return value;
}

void ValueFunction::setTargetStatistics(double mean, double std_dev) {
  const int last = network_.numLayers() - 1;
  const int offset = network_.weightOffset(last);
  const int hidden = network_.layerInputSize(last);  // W_last is 1 x hidden
  const double ratio = state_.target_std / std_dev;
  state_.theta.segment(offset, hidden) *= ratio;
  double& bias = state_.theta(offset + hidden);
  bias = (state_.target_std * bias + state_.target_mean - mean) / std_dev;
  state_.target_mean = mean;
  state_.target_std = std_dev;
}

void ValueFunction::adamStep() {
  ++state_.adam_steps;
  const double b1 = settings_.beta1, b2 = settings_.beta2;
  state_.adam_m = b1 * state_.adam_m + (1.0 - b1) * gradient_;
  state_.adam_v = b2 * state_.adam_v + (1.0 - b2) * gradient_.cwiseAbs2();
  const double t = static_cast<double>(state_.adam_steps);
  const double m_correction = 1.0 / (1.0 - std::pow(b1, t));
  const double v_correction = 1.0 / (1.0 - std::pow(b2, t));
  state_.theta.array() -= settings_.learning_rate * (state_.adam_m.array() * m_correction) /
                          ((state_.adam_v.array() * v_correction).sqrt() + settings_.adam_epsilon);
}

void ValueFunction::minibatchGradient(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                                      const Eigen::MatrixXf& observations_f, int start,
                                      int batch) {
  if (settings_.single_precision) {
    for (int j = 0; j < batch; ++j) {
      minibatch_observations_f_.col(j) = observations_f.col(order_[start + j]);
    }
    theta_f_ = state_.theta.cast<float>();
    network_.forward(theta_f_, minibatch_observations_f_, &workspace_f_, &minibatch_outputs_f_);
    minibatch_outputs_f_.row(0) -= minibatch_targets_.transpose().cast<float>();
    minibatch_outputs_f_ *= 1.0f / static_cast<float>(batch);
    network_.vjp(theta_f_, minibatch_outputs_f_, &workspace_f_, &gradient_f_);
    gradient_ = gradient_f_.cast<double>();
  } else {
    for (int j = 0; j < batch; ++j) {
      minibatch_observations_.col(j) = observations.col(order_[start + j]);
    }
    network_.forward(state_.theta, minibatch_observations_, &workspace_, &minibatch_outputs_);
    minibatch_outputs_.row(0) -= minibatch_targets_.transpose();
    minibatch_outputs_ /= static_cast<double>(batch);
    network_.vjp(state_.theta, minibatch_outputs_, &workspace_, &gradient_);
  }
}

void ValueFunction::blockGradient(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                                  const Eigen::MatrixXf& observations_f, int start, int batch,
                                  int b) {
  FitBlock& block = blocks_[static_cast<std::size_t>(b)];
  const Eigen::Index columns = block.end - block.begin;
  const auto targets = minibatch_targets_.segment(block.begin, columns);
  if (settings_.single_precision) {
    for (Eigen::Index j = 0; j < columns; ++j) {
      block.observations_f.col(j) = observations_f.col(order_[start + block.begin + j]);
    }
    network_.forward(theta_f_, block.observations_f, &block.workspace_f, &block.outputs_f);
    block.outputs_f.row(0) -= targets.transpose().cast<float>();
    block.outputs_f *= 1.0f / static_cast<float>(batch);
    network_.vjp(theta_f_, block.outputs_f, &block.workspace_f, &block.gradient_f);
    block.gradient = block.gradient_f.cast<double>();
  } else {
    for (Eigen::Index j = 0; j < columns; ++j) {
      block.observations.col(j) = observations.col(order_[start + block.begin + j]);
    }
    network_.forward(state_.theta, block.observations, &block.workspace, &block.outputs);
    block.outputs.row(0) -= targets.transpose();
    block.outputs /= static_cast<double>(batch);
    network_.vjp(state_.theta, block.outputs, &block.workspace, &block.gradient);
  }
}

double ValueFunction::batchLoss(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                                const Eigen::MatrixXf& observations_f,
                                const Eigen::Ref<const Eigen::VectorXd>& targets) {
  const Eigen::Index n = targets.size();
  if (!settings_.single_precision) {
    Eigen::VectorXd values;
    predictInto(observations, &workspace_, &minibatch_outputs_, &values);
    return (values - targets).squaredNorm() / static_cast<double>(n);
  }
  theta_f_ = state_.theta.cast<float>();
  double sum = 0.0;
  for (Eigen::Index start = 0; start < n; start += kPredictColumns) {
    const Eigen::Index columns = std::min(kPredictColumns, n - start);
    network_.forward(theta_f_, observations_f.middleCols(start, columns), &workspace_f_,
                     &minibatch_outputs_f_);
    sum += (minibatch_outputs_f_.row(0).transpose().cast<double>().array() * state_.target_std +
            state_.target_mean - targets.segment(start, columns).array())
               .square()
               .sum();
  }
  return sum / static_cast<double>(n);
}

ValueFitStats ValueFunction::fit(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                                 const Eigen::Ref<const Eigen::VectorXd>& targets) {
  checkBatch(observations, targets, "ValueFunction::fit");
  const int n = static_cast<int>(targets.size());
  ValueFitStats stats;
  Eigen::MatrixXf observations_f;
  if (settings_.single_precision) observations_f = observations.cast<float>();
  stats.loss_before = batchLoss(observations, observations_f, targets);

  const double mean = targets.mean();
  const double std_dev = std::sqrt((targets.array() - mean).square().mean());
  setTargetStatistics(mean, std::max(std_dev, kMinTargetStd));

  const int batch = std::min(settings_.minibatch_size, n);
  if (static_cast<int>(order_.size()) != n) order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0);
  if (minibatch_targets_.size() != batch) minibatch_targets_.resize(batch);
  if (settings_.single_precision) {
    if (minibatch_observations_f_.cols() != batch) {
      minibatch_observations_f_.resize(observationSize(), batch);
    }
  } else if (minibatch_observations_.cols() != batch) {
    minibatch_observations_.resize(observationSize(), batch);
  }
  // settings_.threads > 1: the minibatch in fixed blocks, one thread each, their
  // gradients added in block order.
  const auto column_blocks = columnBlocks(batch, settings_.threads);
  std::unique_ptr<BlockThreads> threads;
  int step_start = 0;  // the minibatch's first position in order_, for the blocks
  const std::function<void(int)> block_work = [&](int b) {
    blockGradient(observations, observations_f, step_start, batch, b);
  };
  if (column_blocks.size() > 1) {
    threads = std::make_unique<BlockThreads>(static_cast<int>(column_blocks.size()));
    blocks_.resize(column_blocks.size());
    for (std::size_t b = 0; b < column_blocks.size(); ++b) {
      FitBlock& block = blocks_[b];
      block.begin = column_blocks[b].first;
      block.end = column_blocks[b].second;
      const Eigen::Index columns = block.end - block.begin;
      if (settings_.single_precision) {
        if (block.observations_f.cols() != columns) block.observations_f.resize(observationSize(), columns);
      } else if (block.observations.cols() != columns) {
        block.observations.resize(observationSize(), columns);
      }
    }
  }
  // The shuffle depends only on (seed, fit index): a restored state replays it exactly.
  std::mt19937_64 rng(splitmix64(state_.seed ^ splitmix64(state_.fits)));
  const double inv_std = 1.0 / state_.target_std;
  for (int epoch = 0; epoch < settings_.epochs; ++epoch) {
    // Fisher-Yates with the engine's raw output: the same order with every standard
    // library (std::shuffle's is implementation-defined); the modulo bias is < 1e-12.
    for (int i = n - 1; i > 0; --i) {
      std::swap(order_[i], order_[static_cast<int>(rng() % static_cast<std::uint64_t>(i + 1))]);
    }
    for (int start = 0; start + batch <= n; start += batch) {
      for (int j = 0; j < batch; ++j) {
        minibatch_targets_(j) = (targets(order_[start + j]) - state_.target_mean) * inv_std;
      }
      if (threads) {
        if (settings_.single_precision) theta_f_ = state_.theta.cast<float>();
        step_start = start;
        threads->run(block_work);
        gradient_ = blocks_[0].gradient;
        for (std::size_t b = 1; b < blocks_.size(); ++b) gradient_ += blocks_[b].gradient;
      } else {
        minibatchGradient(observations, observations_f, start, batch);
      }
      adamStep();
      ++stats.steps;
    }
  }
  ++state_.fits;
  stats.loss_after = batchLoss(observations, observations_f, targets);
  return stats;
}

void ValueFunction::setState(const ValueFunctionState& state) {
  const Eigen::Index p = network_.numParameters();
  if (state.theta.size() != p || state.adam_m.size() != p || state.adam_v.size() != p) {
    throw std::invalid_argument("ValueFunction::setState: theta, adam_m and adam_v need " +
                                std::to_string(p) + " entries, got " +
                                std::to_string(state.theta.size()) + ", " +
                                std::to_string(state.adam_m.size()) + ", " +
                                std::to_string(state.adam_v.size()));
  }
  if (!state.theta.allFinite() || !state.adam_m.allFinite() || !state.adam_v.allFinite() ||
      !std::isfinite(state.target_mean) || !std::isfinite(state.target_std) ||
      !(state.target_std > 0.0) || (state.adam_v.array() < 0.0).any()) {
    throw std::invalid_argument("ValueFunction::setState: entries must be finite, adam_v >= 0 "
                                "and target_std > 0");
  }
  state_ = state;
}

}  // namespace trpo_ros
