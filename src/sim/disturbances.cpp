#include "trpo_ros/sim/disturbances.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "trpo_ros/sim/sim_state.h"
#include "trpo_ros/sim/task_file.h"

namespace trpo_ros {

ObservationNoise::ObservationNoise(const Task& task) {
  const std::vector<ObservationEntry>& entries = task.observation;
  // The last term that names an entry sets its noise.
  std::vector<int> term_of(entries.size(), -1);
  const std::vector<ObservationNoiseTerm>& terms = task.robustness.observation_noise;
  for (std::size_t t = 0; t < terms.size(); ++t) {
    const ObservationNoiseTerm& term = terms[t];
    if (term.index >= 0 && term.index >= task.observationSize()) {
      throw std::invalid_argument(term.key + ".index: past the observation's " +
                                  std::to_string(task.observationSize()) + " entries");
    }
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const ObservationEntry& e = entries[i];
      if (e.lag > 0 || e.quantity == Quantity::kLastAction) continue;
      const bool match =
          term.index >= 0 ? static_cast<int>(i) == term.index
                          : observationTypeName(e.quantity) == term.type &&
                                (term.joints.empty() ||
                                 std::find(term.joints.begin(), term.joints.end(), e.name) != term.joints.end());
      if (match) term_of[i] = static_cast<int>(t);
    }
  }
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (term_of[i] < 0) continue;
    const ObservationNoiseTerm& term = terms[static_cast<std::size_t>(term_of[i])];
    if (!(term.scale > 0.0) || !std::isfinite(term.scale)) {
      throw std::invalid_argument(term.key + ".scale: must be finite and > 0");
    }
    entries_.push_back(static_cast<int>(i));
    scale_.push_back(term.scale);
    normal_.push_back(term.normal);
  }
  normal_draws_.resize(static_cast<Eigen::Index>(entries_.size()));
}

void ObservationNoise::draw(Rng* rng, Eigen::Ref<Eigen::VectorXd> noise) {
  // One N(0, 1) per noisy entry, drawn first, then the uniforms: a fixed number of draws
  // per observation.
  const bool any_normal = std::find(normal_.begin(), normal_.end(), true) != normal_.end();
  if (any_normal) rng->fillNormal(normal_draws_);
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    const double s = scale_[k];
    noise[entries_[k]] = normal_[k] ? s * normal_draws_[static_cast<Eigen::Index>(k)] : rng->uniform(-s, s);
  }
}

CommandDelay::CommandDelay(const DelayRange& range, int commands, double timestep, int frame_skip)
    : enabled_(range.enabled), range_(range), timestep_(timestep), commands_(commands) {
  if (!enabled_) return;
  if (!(range.low >= 0.0 && range.low <= range.high && std::isfinite(range.high))) {
    throw std::invalid_argument("action_delay: needs finite 0 <= low <= high");
  }
  max_delay_steps_ = static_cast<int>(std::lround(range.high / timestep));
  // Commands still waiting at any time: the ones given in the last delay's steps.
  const int slots = max_delay_steps_ / frame_skip + 2;
  queue_.resize(commands, slots);
  due_.assign(static_cast<std::size_t>(slots), 0);
}

void CommandDelay::reset(Rng* rng) {
  if (!enabled_) return;
  delay_steps_ = static_cast<int>(std::lround(rng->uniform(range_.low, range_.high) / timestep_));
  delay_steps_ = std::min(delay_steps_, max_delay_steps_);
  head_ = 0;
  count_ = 0;
}

void CommandDelay::give(std::int64_t now, const Eigen::Ref<const Eigen::VectorXd>& command) {
  const int slots = static_cast<int>(due_.size());
  if (count_ == slots) {  // cannot happen with the sizing above; keep the newest
    head_ = (head_ + 1) % slots;
    --count_;
  }
  const int slot = (head_ + count_) % slots;
  queue_.col(slot) = command;
  due_[static_cast<std::size_t>(slot)] = now + delay_steps_;
  ++count_;
}

bool CommandDelay::due(std::int64_t now, Eigen::Ref<Eigen::VectorXd> command) {
  bool any = false;
  const int slots = static_cast<int>(due_.size());
  // The newest of the commands due (a delay shorter than a step leaves one at most).
  while (count_ > 0 && due_[static_cast<std::size_t>(head_)] <= now) {
    command = queue_.col(head_);
    head_ = (head_ + 1) % slots;
    --count_;
    any = true;
  }
  return any;
}

void CommandDelay::saveState(std::uint32_t* delay_steps, std::vector<double>* queued,
                             std::vector<std::uint32_t>* due_steps) const {
  *delay_steps = static_cast<std::uint32_t>(delay_steps_);
  queued->clear();
  due_steps->clear();
  const int slots = static_cast<int>(due_.size());
  for (int k = 0; k < count_; ++k) {
    const int slot = (head_ + k) % slots;
    for (int c = 0; c < commands_; ++c) queued->push_back(queue_(c, slot));
    due_steps->push_back(static_cast<std::uint32_t>(due_[static_cast<std::size_t>(slot)]));
  }
}

void CommandDelay::restoreState(std::uint32_t delay_steps, const std::vector<double>& queued,
                                const std::vector<std::uint32_t>& due_steps, std::int64_t now) {
  if (!enabled_) {
    if (delay_steps != 0 || !queued.empty() || !due_steps.empty()) {
      throw std::invalid_argument("SimState.action_delay_steps / queued_commands: the task has no action_delay");
    }
    return;
  }
  if (static_cast<int>(delay_steps) > max_delay_steps_) {
    throw std::invalid_argument("SimState.action_delay_steps: " + std::to_string(delay_steps) +
                                " MuJoCo steps, past the task's action_delay of " +
                                std::to_string(max_delay_steps_));
  }
  const int slots = static_cast<int>(due_.size());
  if (queued.size() != due_steps.size() * static_cast<std::size_t>(commands_) ||
      static_cast<int>(due_steps.size()) > slots) {
    throw std::invalid_argument("SimState.queued_commands: " + std::to_string(queued.size()) +
                                " values for " + std::to_string(due_steps.size()) + " due steps (" +
                                std::to_string(commands_) + " per command, at most " +
                                std::to_string(slots) + " commands)");
  }
  checkFiniteEntries("queued_commands", queued);
  for (std::size_t k = 0; k < due_steps.size(); ++k) {
    if (static_cast<std::int64_t>(due_steps[k]) < now || (k > 0 && due_steps[k] < due_steps[k - 1]) ||
        static_cast<std::int64_t>(due_steps[k]) > now + delay_steps) {
      throw std::invalid_argument("SimState.command_due_steps[" + std::to_string(k) + "]: " +
                                  std::to_string(due_steps[k]) + " is not a pending step from " +
                                  std::to_string(now) + " (within the delay, in order)");
    }
  }
  delay_steps_ = static_cast<int>(delay_steps);
  head_ = 0;
  count_ = static_cast<int>(due_steps.size());
  for (int k = 0; k < count_; ++k) {
    for (int c = 0; c < commands_; ++c) {
      queue_(c, k) = queued[static_cast<std::size_t>(k * commands_ + c)];
    }
    due_[static_cast<std::size_t>(k)] = due_steps[static_cast<std::size_t>(k)];
  }
}

ObservationDelay::ObservationDelay(const DelayRange& range, int size, double dt)
    : enabled_(range.enabled), range_(range), dt_(dt) {
  if (!enabled_) return;
  if (!(range.low >= 0.0 && range.low <= range.high && std::isfinite(range.high))) {
    throw std::invalid_argument("observation_delay: needs finite 0 <= low <= high");
  }
  max_delay_steps_ = static_cast<int>(std::lround(range.high / dt));
  readings_ = Eigen::MatrixXd::Zero(size, max_delay_steps_ + 1);
}

void ObservationDelay::reset(Rng* rng) {
  if (!enabled_) return;
  delay_steps_ = static_cast<int>(std::lround(rng->uniform(range_.low, range_.high) / dt_));
  delay_steps_ = std::min(delay_steps_, max_delay_steps_);
  head_ = 0;
  count_ = 0;
}

void ObservationDelay::delay(Eigen::Ref<Eigen::VectorXd> reading) {
  const int columns = max_delay_steps_ + 1;
  head_ = (head_ + columns - 1) % columns;
  readings_.col(head_) = reading;
  count_ = std::min(count_ + 1, columns);
  // The reading delaySteps() steps old, or the oldest kept (the episode's first).
  const int age = std::min(delay_steps_, count_ - 1);
  reading = readings_.col((head_ + age) % columns);
}

void ObservationDelay::saveState(std::uint32_t* delay_steps, std::vector<double>* readings) const {
  *delay_steps = static_cast<std::uint32_t>(delay_steps_);
  readings->clear();
  const int columns = max_delay_steps_ + 1;
  for (int k = 0; k < count_; ++k) {
    const int column = (head_ + k) % columns;
    readings->insert(readings->end(), readings_.col(column).data(),
                     readings_.col(column).data() + readings_.rows());
  }
}

void ObservationDelay::restoreState(std::uint32_t delay_steps, const std::vector<double>& readings) {
  if (!enabled_) {
    if (delay_steps != 0 || !readings.empty()) {
      throw std::invalid_argument("SimState.observation_delay_steps / delayed_readings: the task has no observation_delay");
    }
    return;
  }
  if (static_cast<int>(delay_steps) > max_delay_steps_) {
    throw std::invalid_argument("SimState.observation_delay_steps: " + std::to_string(delay_steps) +
                                " steps, past the task's observation_delay of " +
                                std::to_string(max_delay_steps_));
  }
  const std::size_t size = static_cast<std::size_t>(readings_.rows());
  const std::size_t columns = static_cast<std::size_t>(max_delay_steps_) + 1;
  if (size == 0 || readings.empty() || readings.size() % size != 0 || readings.size() / size > columns) {
    throw std::invalid_argument("SimState.delayed_readings: " + std::to_string(readings.size()) +
                                " values, expected 1 to " + std::to_string(columns) + " readings of " +
                                std::to_string(size));
  }
  checkFiniteEntries("delayed_readings", readings);
  delay_steps_ = static_cast<int>(delay_steps);
  head_ = 0;
  count_ = static_cast<int>(readings.size() / size);
  for (int k = 0; k < count_; ++k) {
    for (std::size_t i = 0; i < size; ++i) {
      readings_(static_cast<Eigen::Index>(i), k) = readings[static_cast<std::size_t>(k) * size + i];
    }
  }
}

PushSchedule::PushSchedule(const Task& task, const mjModel* model) : timestep_(model->opt.timestep) {
  for (const PushTerm& term : task.robustness.perturbation) {
    Push push;
    push.term = term;
    push.body = mj_name2id(model, mjOBJ_BODY, term.body.c_str());
    if (push.body <= 0) {
      std::string bodies;
      for (int b = 1; b < model->nbody; ++b) {
        const char* name = mj_id2name(model, mjOBJ_BODY, b);
        if (name != nullptr) bodies += (bodies.empty() ? "" : ", ") + std::string(name);
      }
      throw TaskFileError("task file '" + task.source_file + "': " + term.key + ".body: '" + term.body +
                          "' is not a body of model '" + task.model_file + "'; its bodies: " + bodies);
    }
    if (!(term.low <= term.high) || !(term.interval_low > 0.0) || !(term.interval_low <= term.interval_high)) {
      throw TaskFileError("task file '" + task.source_file + "': " + term.key +
                          ": needs low <= high and 0 < interval low <= interval high");
    }
    push.pulse_steps = term.kind == PushKind::kVelocity
                           ? 1
                           : std::max(1, static_cast<int>(std::lround(term.duration / timestep_)));
    pushes_.push_back(push);
  }
}

std::int64_t PushSchedule::interval(const Push& push, Rng* rng) const {
  const double seconds = rng->uniform(push.term.interval_low, push.term.interval_high);
  return std::max<std::int64_t>(1, std::llround(seconds / timestep_));
}

void PushSchedule::reset(Rng* rng) {
  for (Push& push : pushes_) {
    push.remaining = 0;
    std::fill(push.force, push.force + 3, 0.0);
    push.next = interval(push, rng);
  }
}

void PushSchedule::apply(std::int64_t now, Rng* rng, const mjModel* model, mjData* data) {
  for (const Push& push : pushes_) mju_zero(data->xfrc_applied + 6 * push.body, 6);
  for (Push& push : pushes_) {
    if (push.remaining == 0 && now >= push.next) {
      std::fill(push.force, push.force + 3, 0.0);
      const double scale = push.term.kind == PushKind::kVelocity
                               ? model->body_subtreemass[push.body] / timestep_
                               : 1.0;
      for (const int axis : push.term.axes) push.force[axis] = scale * rng->uniform(push.term.low, push.term.high);
      push.remaining = push.pulse_steps;
      push.next = now + interval(push, rng);
    }
    if (push.remaining > 0) {
      for (int i = 0; i < 3; ++i) data->xfrc_applied[6 * push.body + i] += push.force[i];
      --push.remaining;
    }
  }
}

void PushSchedule::write(mjData* data) const {
  for (const Push& push : pushes_) mju_zero(data->xfrc_applied + 6 * push.body, 6);
  for (const Push& push : pushes_) {
    if (push.remaining == 0) continue;
    for (int i = 0; i < 3; ++i) data->xfrc_applied[6 * push.body + i] += push.force[i];
  }
}

void PushSchedule::saveState(std::vector<std::uint32_t>* next, std::vector<std::uint32_t>* remaining,
                             std::vector<double>* force) const {
  next->clear();
  remaining->clear();
  force->clear();
  for (const Push& push : pushes_) {
    next->push_back(static_cast<std::uint32_t>(push.next));
    remaining->push_back(static_cast<std::uint32_t>(push.remaining));
    force->insert(force->end(), push.force, push.force + 3);
  }
}

void PushSchedule::restoreState(const std::vector<std::uint32_t>& next,
                                const std::vector<std::uint32_t>& remaining,
                                const std::vector<double>& force, std::int64_t now) {
  const std::size_t n = pushes_.size();
  if (next.size() != n || remaining.size() != n || force.size() != 3 * n) {
    throw std::invalid_argument("SimState.push_next / push_remaining / push_force: " +
                                std::to_string(next.size()) + ", " + std::to_string(remaining.size()) +
                                ", " + std::to_string(force.size()) + " entries; the task has " +
                                std::to_string(n) + " perturbation terms (3 force values each)");
  }
  checkFiniteEntries("push_force", force);
  for (std::size_t k = 0; k < n; ++k) {
    if (static_cast<std::int64_t>(next[k]) < now) {
      throw std::invalid_argument("SimState.push_next[" + std::to_string(k) + "]: step " +
                                  std::to_string(next[k]) + " is already past (" + std::to_string(now) + ")");
    }
    if (static_cast<int>(remaining[k]) > pushes_[k].pulse_steps) {
      throw std::invalid_argument("SimState.push_remaining[" + std::to_string(k) + "]: " +
                                  std::to_string(remaining[k]) + " steps, longer than the push (" +
                                  std::to_string(pushes_[k].pulse_steps) + ")");
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    pushes_[k].next = next[k];
    pushes_[k].remaining = static_cast<int>(remaining[k]);
    std::copy(force.begin() + static_cast<std::ptrdiff_t>(3 * k),
              force.begin() + static_cast<std::ptrdiff_t>(3 * k + 3), pushes_[k].force);
  }
}

}  // namespace trpo_ros
