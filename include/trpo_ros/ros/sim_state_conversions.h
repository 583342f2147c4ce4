#pragma once
/// @file sim_state_conversions.h
/// trpo_ros/SimState (the message of ~get_state, ~set_state, ~step and
/// ~rollout_from_state) <-> the simulation's snapshot (sim/sim_state.h, SimSnapshot).

#include <trpo_ros/SimState.h>

#include "trpo_ros/sim/sim_state.h"

namespace trpo_ros {

/// The message form of a snapshot (a field-for-field copy).
SimState toMsg(const SimSnapshot& state);

/// A snapshot received as a message. Checks what does not depend on a model: every
/// float finite, rng_state of Rng::kStateWords words. Sizes against the model are
/// checked by Environment::restore.
/// @throws std::invalid_argument whose message names the field (and entry).
SimSnapshot fromMsg(const SimState& msg);

}  // namespace trpo_ros
