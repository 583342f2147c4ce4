#pragma once
/// @file experience_bounds.h
/// The largest values a task can produce, for screening experience that arrives over
/// the network (experience_screen.h). Sound, not tight: each follows from MuJoCo's own
/// guarantees and the task's definition (task.h), so no genuine batch is ever rejected.
///  - MuJoCo resets a simulation whose qpos, qvel or qacc has an entry beyond mjMAXVAL
///    = 1e10 (mj_checkPos, mj_checkVel, mj_checkAcc in every mj_step), so every joint
///    position and velocity a sampler observes satisfies |x| <= 1e10.
///  - A contact force on the robot is at most M (1e10 + g), M its mass (a larger one
///    would accelerate it beyond MuJoCo's bound).
///  - Observation entry i: its clip (e.g. hopper's velocities, 10) if the task clips
///    it, else 1e10 (a contact force: M (1e10 + g)).
///  - Reward of one step, the sum of the task's terms (task.h): a forward velocity is at
///    most 2e10 / dt (a position moves at most 2e10 per step); u, the applied control,
///    is clamped to the actuator's range, so |u|^2 <= sum_j max(low_j^2, high_j^2)
///    (position mode: u = tau / gear of the PD law, |tau| <= kp (|q0| + scale + 1e10) +
///    kd 1e10 where the actuator has no range); an alive bonus is 1; a
///    contact cost at most 3 x bodies x (its clip, or M (1e10 + g))^2; a foot's impact
///    term max(0, F / (M g) - 1)^2 at most (1e10 / g + 1)^2. bound.reward is the sum of
///    |weight| x these.
///  - An episode return: at most episode_limit steps of that; a vine Q-value: at most
///    rollout_length steps of it (discounting only shrinks it).

#include "trpo_ros/core/experience_screen.h"
#include "trpo_ros/sim/environment.h"

namespace trpo_ros {

/// MuJoCo's bound on every qpos, qvel and qacc entry (mjMAXVAL).
constexpr double kMujocoMaxValue = 1e10;

/// The bounds of `environment`'s task (file comment); vine branches of
/// `vine_rollout_length` steps.
ExperienceBounds experienceBounds(const Environment& environment, int vine_rollout_length);

}  // namespace trpo_ros
