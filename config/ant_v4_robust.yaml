# Training parameters of task ant_v4_robust (config/tasks/ant_v4_robust.yaml, picked by
# ./trpo train --task-file config/tasks/ant_v4_robust.yaml): config/ant_v4.yaml's, but 3M
# steps and 8192-step batches, as config/hopper_robust.yaml and config/walker2d_robust.yaml
# (a randomised task draws a new world per episode; larger batches average the gradient
# over more of them). What follows is config/ant_v4.yaml's own header.
#
# Training parameters for the built-in ant_v4 (Gymnasium Ant-v4): robots/ant/training.yaml's,
# i.e. config/hopper.yaml's (every knob is documented there) with a smaller initial noise.
# Train: ./trpo train --task ant_v4

# --- Budget and run -----------------------------------------------------------------
total_steps: 3000000       # training budget; iterations = ceil(total_steps / steps per iteration)
iterations: 0              # >0 overrides total_steps (train.launch's iterations arg sets it)
timeout: 60.0              # s: an iteration fails if no batch arrives for this long

# --- Policy ----------------------------------------------------------------------------
policy:
  hidden_sizes: [64, 64]   # tanh hidden layers; [] = linear
  initial_log_std: -1.0    # Gaussian log-std at initialisation: std 0.37 (hopper: 0, std 1; with std 1 the ant's control cost, 0.5 |u|^2 over 8 motors, outweighs its alive bonus)
  output_scale: 0.01       # row norm of the initial output layer (near-zero initial mean)
  observation_clip: 5.0    # normalised observations are clipped to +-this

# --- Single path (paper section 5.1) ---------------------------------------------------
batch_steps: 8192          # environment steps per iteration, all workers together (several episodes: the gradient averages over that many drawn worlds)
max_request_steps: 50000   # most steps one worker samples per message (larger batches: more rounds)

# --- Vine (paper section 5.2) ----------------------------------------------------------
vine:
  trunks: 16               # trunk rollouts per iteration, all workers together
  trunk_length: 1000       # environment steps per trunk (episodes restart inside)
  q_values: 2500           # rollout-set states x actions_per_state per iteration
  actions_per_state: 4     # K: actions tried per state (from the policy), branches share noise
  rollout_length: 100      # environment steps per branch (discounted return = Q estimate)

# --- Returns and advantages ------------------------------------------------------------
gamma: 0.995               # discount (paper: 0.99; modular_rl: 0.995, measured more robust here); also the vine branch discount
gae_lambda: 0.97           # GAE lambda for single-path advantages (1: Monte Carlo returns - V; modular_rl: 0.97)
standardize_advantages: true  # advantages -> mean 0, std 1 before the step
normalize_observations: true  # running mean/std normaliser, saved with the policy
reward_normalization:      # sb3 VecNormalize's reward scaling (RL-Zoo's normalize: true); single path only
  enabled: false           # rewards / sqrt(var + 1e-8) of a running discounted return, per worker, learner-side
  gamma: 0.995             # discount of that running return (RL-Zoo passes the task's gamma; VecNormalize's default 0.99)
  clip: 10.0               # normalised rewards clipped to +-this (VecNormalize's clip_reward)

# --- TRPO step (paper section 6, appendix C) ------------------------------------------
trpo:
  step_rule: trpo          # trpo, natural_gradient (eq. 17), empirical_fisher or max_kl (eq. 11)
  max_kl: 0.01             # delta: bound on the mean KL(old || new) per iteration (paper: 0.01)
  cg_iterations: 15        # conjugate gradient iterations (paper: 10; 15 as sb3-contrib)
  cg_residual_tol: 1.0e-10 # CG stops early below this squared residual
  damping: 0.1             # A + damping I in the Fisher-vector product
  fvp_subsample: 1.0       # fraction of states in the FVP (paper: 10% of 1M; 2048 states are cheap)
  backtrack_ratio: 0.8     # line search shrinks the step by this factor
  max_backtracks: 10       # line-search candidates before the step is rejected
  natural_step_size: 0.1   # step of natural_gradient only (1/lambda of eq. 17)

# --- Value function (baseline for GAE; single path only) ------------------------------
value_function:
  hidden_sizes: [64, 64]   # tanh hidden layers
  epochs: 10               # Adam passes over the batch per iteration
  minibatch_size: 128      # samples per Adam step
  learning_rate: 1.0e-3    # Adam step size
  threads: 1               # threads of the fit: each minibatch in this many fixed sample blocks (results depend on this number, not on timing)
