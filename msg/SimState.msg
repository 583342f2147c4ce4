# Everything that determines a simulation's future: restoring it and replaying the
# same controls gives a bit-identical trajectory.
string task
float64 time                  # simulated seconds
float64[] qpos                # nq
float64[] qvel                # nv
float64[] act                 # na
float64[] ctrl                # nu
float64[] qacc_warmstart      # nv, the constraint solver's warm start
float64[] mocap_pos           # 3 * nmocap
float64[] mocap_quat          # 4 * nmocap
uint64[] rng_state            # the task's random number generator (reset noise)
uint32 episode_step           # environment steps since the last reset
