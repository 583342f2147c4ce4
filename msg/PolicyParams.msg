# A complete policy, as published (latched) on /policy by the learner.
uint32 version
string task
string distribution           # "gaussian" (continuous) or "categorical" (discrete)
uint32 observation_size
uint32 action_size            # action dimensions (gaussian) or number of actions (categorical)
uint32[] hidden_sizes         # tanh hidden layers; empty means a linear policy
float64[] theta               # all parameters, layer by layer, then log-std for gaussian
float64[] obs_mean            # observation normaliser
float64[] obs_std
float64 obs_clip
float64[] action_low          # control range, one per actuator
float64[] action_high
string[] joint_names          # joints whose positions and velocities make the observation
float64 obs_count             # observations merged into the normaliser so far
float64 initial_log_std       # architecture: Gaussian log-std at initialisation
float64 output_scale          # architecture: row norm of the initial output layer
# The deployment recipe, as the policy file's (docs/policy_file.md, fields 21-27), so that
# a controller following /policy needs no task file or model (empty: unknown).
string task_definition        # the task file's YAML text (config/tasks.md)
string[] actuator_names       # actuators in action order
float64[] actuator_gear       # effort (N m or N) per unit of control, per actuator
float64 control_period        # s per control step (frame skip x timestep); 0: unknown
string[] actuator_joints      # the joint each actuator drives, in action order
