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
# A task's sim-to-real terms and observation memory (config/tasks.md); empty / 0 without:
float64[] observation         # the observation as given to the policy (noisy, with memory)
float64[] randomization       # this episode's model draws, in the task's term order
uint32 action_delay_steps     # MuJoCo steps a command waits before it acts
float64[] queued_commands     # commands given, not yet acting: nu each, oldest first
uint32[] command_due_steps    # MuJoCo step (since reset) at which each queued command acts
float64[] pd_targets          # position mode: the PD targets in effect (m or rad)
float64[] observation_history # remembered observation frames, newest first
float64[] last_action         # the last command, in action units
uint32[] push_next            # per perturbation term: MuJoCo step of its next push
uint32[] push_remaining       # per perturbation term: MuJoCo steps its push still acts
float64[] push_force          # per perturbation term: its force (N, world x, y, z)
uint32 observation_delay_steps  # environment steps the sensors' readings lag
float64[] delayed_readings    # the readings kept for that (observation size each), newest first
