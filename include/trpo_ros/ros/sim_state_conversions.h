#pragma once
/// @file sim_state_conversions.h
/// trpo_ros/SimState (the message of ~get_state, ~set_state, ~step and
/// ~rollout_from_state) <-> the simulation's snapshot struct (sim/sim_state.h).
///
/// Both are named trpo_ros::SimState: the message's generated header declares
/// `typedef SimState_<std::allocator<void>> SimState` in the same namespace as the
/// simulation's struct. This header includes the generated header with that typedef
/// renamed to trpo_ros::SimStateMsg (a typedef name is not part of any symbol, so the
/// rename is local to the compiler's view), so both types can be used in one file.
/// Include it BEFORE any generated trpo_ros header that uses the message (GetState.h,
/// SetState.h, Step.h, RolloutFromState.h).

#ifdef TRPO_ROS_MESSAGE_SIMSTATE_H
#error "include trpo_ros/ros/sim_state_conversions.h before any generated trpo_ros header using trpo_ros/SimState"
#endif
#define SimState SimStateMsg
#include <trpo_ros/SimState.h>
#undef SimState

#include "trpo_ros/sim/sim_state.h"

namespace trpo_ros {

/// The message form of a snapshot (a field-for-field copy).
SimStateMsg toMsg(const SimState& state);

/// A snapshot received as a message. Checks what does not depend on a model: every
/// float finite, rng_state of Rng::kStateWords words. Sizes against the model are
/// checked by Environment::restore.
/// @throws std::invalid_argument whose message names the field (and entry).
SimState fromMsg(const SimStateMsg& msg);

}  // namespace trpo_ros
