# What the learner asks of the rollout workers, latched on /learner/sample_request.
# Every worker whose policy has policy_version answers each (policy_version, request_id)
# once, with ONE TrajectoryBatch of this size carrying the same request_id. The learner
# sends the whole sampling recipe, so workers need only a task and a seed.
# mode "" means the learner is not gathering: stay idle.
uint32 policy_version
uint32 request_id             # 1, 2, ... within a policy version (a top-up when workers left)
string run_id                 # the learner's id of this run (new at every start): workers echo it
string mode                   # "single_path", "vine" or "" (idle)
uint32 steps                  # single path: environment steps of this batch
# Vine (paper section 5.2, Table 2 knobs), for this batch:
uint32 vine_trunks            # trunk rollouts
uint32 vine_trunk_length      # environment steps per trunk
uint32 vine_q_values          # rollout-set states x actions_per_state
uint32 vine_actions_per_state # K
uint32 vine_rollout_length    # environment steps per branch
float64 vine_gamma            # discount of the branch returns
