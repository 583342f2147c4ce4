# The TRPO paper's Table 2 settings for the hopper, single path: 1000 x 1000 steps
# per iteration; 200 iterations, delta 0.01, gamma 0.99, one hidden layer of
# 50 tanh units. Run:
#   roslaunch trpo_ros train.launch task:=hopper_paper mode:=single_path \
#     config:=$(rospack find trpo_ros)/config/paper_hopper_single_path.yaml
# Single-path returns use lambda 1 (section 5.1: discounted sums of future rewards,
# here minus the value baseline); batch_steps is the Table 2 single-path size in
# both files. The paper does not give the value function; ours is below.
# train.launch loads this file into the learner's and each rollout node's private
# namespace; the task and mode come from train.launch's args. Every knob is below.
# Units: steps are environment steps (frame_skip MuJoCo steps each).

# --- Budget and run -----------------------------------------------------------------
total_steps: 200000000     # training budget; iterations = ceil(total_steps / steps per iteration)
iterations: 200            # >0 overrides total_steps (train.launch's iterations arg sets it)
timeout: 120.0             # s: an iteration fails if no batch arrives for this long

# --- Policy (paper Fig. 3: one hidden layer of 50 tanh units) -------------------------
policy:
  hidden_sizes: [50]       # tanh hidden layers; [] = linear
  initial_log_std: 0.0     # Gaussian log-std at initialisation (0: std 1, control units)
  output_scale: 0.01       # row norm of the initial output layer (near-zero initial mean)
  observation_clip: 5.0    # normalised observations are clipped to +-this
orthogonal_init: false     # initial weights of both networks: false normc rows (norm 1; output_scale on the output layer), true orthogonal with gain sqrt(2) in hidden layers (sb3's ortho_init)

# --- Single path (paper section 5.1) ---------------------------------------------------
batch_steps: 1000000       # environment steps per iteration, all workers together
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
gae_lambda: 1.0            # GAE lambda for single-path advantages (1: Monte Carlo returns - V)
standardize_advantages: true  # advantages -> mean 0, std 1 before the step
normalize_observations: true  # running mean/std normaliser, saved with the policy
normalize_as_sampled: false  # true: the step and the value fit see observations as the behaviour policy normalised them (sb3); the batch joins the statistics after

# --- TRPO step (paper section 6, appendix C) ------------------------------------------
trpo:
  step_rule: trpo          # trpo, natural_gradient (eq. 17), empirical_fisher or max_kl (eq. 11)
  max_kl: 0.01             # delta: bound on the mean KL(old || new) per iteration (paper: 0.01)
  cg_iterations: 10        # conjugate gradient iterations (paper: 10)
  cg_residual_tol: 1.0e-10 # CG stops early below this squared residual
  damping: 0.1             # A + damping I in the Fisher-vector product
  fvp_subsample: 0.1       # fraction of states in the Fisher-vector product (paper: 10%)
  backtrack_ratio: 0.8     # line search shrinks the step by this factor
  max_backtracks: 10       # line-search candidates before the step is rejected
  natural_step_size: 0.1   # step of natural_gradient only (1/lambda of eq. 17)

# --- Value function (baseline for GAE; single path only) ------------------------------
value_function:
  hidden_sizes: [64, 64]   # tanh hidden layers
  epochs: 10               # Adam passes over the batch per iteration
  minibatch_size: 64       # samples per Adam step
  learning_rate: 1.0e-3    # Adam step size
  threads: 1               # threads of the fit: each minibatch in this many fixed sample blocks (results depend on this number, not on timing)
