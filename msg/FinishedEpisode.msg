# An episode that ended in a rollout slice (rcbc::rl::FinishedEpisode).
int64 id                          # episodes started x slots + slot: unique in the run
float64 env_return                # undiscounted env reward
float64 discounted_return         # sum of gamma^t r_t from the reset
int32 length
float64 alpha                     # alpha-conditioned training: the episode's alpha (else 0)
float64 old_start_value           # model correction: V_old(s0) (else 0)
