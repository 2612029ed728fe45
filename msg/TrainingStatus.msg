# Published by trainer_node on ~status once per training iteration.
Header header
uint32 iteration
uint64 env_steps              # environment steps so far
float64 alpha                 # current alpha (threshold = alpha * R_max)
float64 threshold             # current reward threshold R-hat
float64 lambda                # RCBC's Lagrange multiplier (mean over states when state-dependent; 0 otherwise)
float64 mu                    # Constrain2's multiplier of its BC constraint (0 otherwise)
float64 constraint_value      # E[Q] - R-hat on this iteration's data (>= 0: constraint holds)
float64 episode_return        # mean undiscounted return of episodes finished this iteration
float64 bc_loss               # behaviour-cloning loss (NLL of demonstrated actions)
float64 smoothness            # mean |delta action| per step (vehicle: steering)
float64 steps_per_second      # env steps per wall-clock second, this iteration
string checkpoint_error       # empty: the last checkpoint save worked (or none was due yet); else why it failed
                              # (training goes on, the previous checkpoint is kept, the next save tries again)
# Remote rollout workers (~remote_workers > 0; all 0 otherwise), counted since the start:
uint32 remote_workers_joined      # workers asked for a slice of the next iteration
uint64 worker_joins               # joins accepted (first ones and rejoins)
uint64 workers_dropped            # slices given up on (no complete slice within ~worker_timeout, or the worker restarted)
uint64 slices_collected_locally   # remote slices the trainer's own envs collected instead
uint64 stale_batches              # rollout batches refused: collected with an older policy version, or too late
uint64 refused_batches            # rollout batches refused: not asked for, or not fitting the slice
