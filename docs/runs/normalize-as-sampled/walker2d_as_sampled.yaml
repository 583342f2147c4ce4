# Default training parameters of task walker2d.
# The task follows Gymnasium's Walker2d-v4 (config/tasks.md), so results compare with
# published numbers (../shared/reference/trpo-implementations.md, section 3). Defaults:
# RL-Zoo's Walker2d settings (2048 steps per iteration, gamma 0.99, lambda 0.95, max KL
# 0.01, damping 0.1, 25 CG iterations, 20 critic epochs). In-process over 5 seeds the
# final evaluation spread from 1419 to 5004 with config/hopper.yaml's 15 CG iterations and
# 10 epochs, from 4074 to 4758 with these (docs/results.md, walker2d_episodes). Results
# are in docs/results.md. The vine knobs are the paper's Table 2 column of the same robot.
# train.launch loads this file into the learner's and each rollout node's private
# namespace; the task and mode come from train.launch's args. Every knob is below.
# Units: steps are environment steps (frame_skip MuJoCo steps each).

# --- Budget and run -----------------------------------------------------------------
total_steps: 1000000       # training budget; iterations = ceil(total_steps / steps per iteration)
iterations: 0              # >0 overrides total_steps (train.launch's iterations arg sets it)
timeout: 60.0              # s: an iteration fails if no batch arrives for this long

# --- Policy ----------------------------------------------------------------------------
policy:
  hidden_sizes: [64, 64]   # tanh hidden layers; [] = linear
  initial_log_std: 0.0     # Gaussian log-std at initialisation (0: std 1, control units)
  output_scale: 0.01       # row norm of the initial output layer (near-zero initial mean)
  observation_clip: 10.0   # normalised observations are clipped to +-this (sb3's VecNormalize clip_obs, RL-Zoo's normalize; with 5, 4 of seeds 0-19 ended below 3000, with 10 none: docs/results.md)
orthogonal_init: false     # initial weights of both networks: false normc rows (norm 1; output_scale on the output layer), true orthogonal with gain sqrt(2) in hidden layers (sb3's ortho_init)

# --- Single path (paper section 5.1) ---------------------------------------------------
batch_steps: 2048          # environment steps per iteration, all workers together (RL-Zoo's choice, as hopper)
max_request_steps: 50000   # most steps one worker samples per message (larger batches: more rounds)

# --- Vine (paper section 5.2) ----------------------------------------------------------
vine:
  trunks: 16               # trunk rollouts per iteration, all workers together
  trunk_length: 1000       # environment steps per trunk (episodes restart inside)
  q_values: 2500           # rollout-set states x actions_per_state per iteration
  actions_per_state: 4     # K: actions tried per state (from the policy), branches share noise
  rollout_length: 100      # environment steps per branch (discounted return = Q estimate)

# --- Returns and advantages ------------------------------------------------------------
gamma: 0.99                # discount (paper: 0.99); also the vine branch discount
gae_lambda: 0.95           # GAE lambda for single-path advantages (1: Monte Carlo returns - V)
standardize_advantages: true  # advantages -> mean 0, std 1 before the step
normalize_observations: true  # running mean/std normaliser, saved with the policy
normalize_as_sampled: true  # true: the step and the value fit see observations as the behaviour policy normalised them (sb3); the batch joins the statistics after
reward_normalization:      # sb3 VecNormalize's reward scaling (RL-Zoo's normalize: true); single path only
  enabled: false           # rewards / sqrt(var + 1e-8) of a running discounted return, per worker, learner-side
  gamma: 0.99              # discount of that running return (RL-Zoo passes the task's gamma; VecNormalize's default 0.99)
  clip: 10.0               # normalised rewards clipped to +-this (VecNormalize's clip_reward)

# --- TRPO step (paper section 6, appendix C) ------------------------------------------
trpo:
  step_rule: trpo          # trpo, natural_gradient (eq. 17), empirical_fisher or max_kl (eq. 11)
  max_kl: 0.01             # delta: bound on the mean KL(old || new) per iteration (paper: 0.01)
  cg_iterations: 25        # conjugate gradient iterations (paper: 10; RL-Zoo's 25)
  cg_residual_tol: 1.0e-10 # CG stops early below this squared residual
  damping: 0.1             # A + damping I in the Fisher-vector product
  fvp_subsample: 1.0       # fraction of states in the FVP (paper: 10% of 1M; 2048 states are cheap)
  fvp_threads: 2           # threads of the FVP: the states in 2 fixed blocks (results depend on this number, not on timing)
  backtrack_ratio: 0.8     # line search shrinks the step by this factor
  max_backtracks: 10       # line-search candidates before the step is rejected
  natural_step_size: 0.1   # step of natural_gradient only (1/lambda of eq. 17)

# --- Value function (baseline for GAE; single path only) ------------------------------
value_function:
  hidden_sizes: [64, 64]   # tanh hidden layers
  epochs: 20               # Adam passes over the batch per iteration (RL-Zoo's 20 critic updates)
  minibatch_size: 128      # samples per Adam step
  learning_rate: 1.0e-3    # Adam step size
  threads: 1               # threads of the fit: each minibatch in this many fixed sample blocks (results depend on this number, not on timing)
