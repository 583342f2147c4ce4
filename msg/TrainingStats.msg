# One TRPO iteration, as published on /learner/stats and returned by /learner/update.
uint32 iteration              # 1-based index of the iteration just done
uint32 policy_version         # version of the policy after this iteration
uint64 env_steps              # environment steps used for training so far (vine branch steps included)
uint32 episodes               # episodes completed in this iteration's batch
float64 mean_return           # mean undiscounted return of those episodes (NaN if none completed)
float64 kl                    # mean KL(old || new) over the batch after the step
float64 max_kl                # max over states of KL(old || new)
float64 entropy               # mean policy entropy before the step (nats)
float64 surrogate_before
float64 surrogate_after
float64 surrogate_improvement # actual improvement of the surrogate
float64 expected_improvement  # first-order prediction g^T (theta_new - theta_old)
uint32 cg_iterations
float64 cg_residual
uint32 line_search_steps
bool step_accepted
float64 value_loss            # mean squared error of the value function after fitting
float64 sampling_seconds      # wall time spent waiting for this iteration's batches
float64 update_seconds        # wall time of the update itself
