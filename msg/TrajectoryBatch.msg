# One batch of experience from one rollout worker, sampled with one policy version.
# Matrices are flattened one sample after another (sample-major), dimensions given.
uint32 policy_version
uint32 request_id             # the learner's SampleRequest this batch answers
string run_id                 # that SampleRequest's run_id (a batch of another run is dropped)
string worker
string task
uint32 observation_size
uint32 action_size            # floats per action (1 for categorical)
uint32 distribution_size      # floats per behaviour distribution
uint64 simulator_steps        # environment steps this batch cost, vine branches included

# Single path data: num_steps samples.
uint32 num_steps
float64[] observations        # num_steps x observation_size (raw, not normalised)
float64[] actions             # num_steps x action_size
float64[] rewards             # num_steps
float64[] distributions       # num_steps x distribution_size, behaviour policy
# Path segments: segment i covers samples [segment_ends[i-1], segment_ends[i]).
uint32[] segment_ends
uint8[] segment_terminal      # 1: ended by termination (value 0 after it); 0: truncated or cut
float64[] final_observations  # segments x observation_size, the observation after the last step
float64[] episode_returns     # undiscounted returns of the episodes completed in this batch

# Vine data (mode vine): rollout set of vine_states states, K actions each.
uint32 vine_states
uint32 vine_actions_per_state
float64[] vine_observations   # vine_states x observation_size
float64[] vine_actions        # vine_states * K x action_size
float64[] vine_distributions  # vine_states x distribution_size, policy at the state
float64[] vine_q              # vine_states * K, discounted return of each branch
