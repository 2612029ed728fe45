# Published by rollout_worker_node on <trainer>/rollout: steps [begin, end) of its slice
# [slice_begin, slice_end) of one iteration, collected with policy `version`. A slice comes in
# one or more batches, in order; the last one (end == slice_end) also carries the slice's
# finished episodes, metric sums and divergences.
Header header
uint64 session                    # the trainer process the policy came from
uint64 version
int32 worker                      # ~index of the worker
int32 slice_begin
int32 slice_end
int32 begin
int32 end
float32[] inputs                  # policy inputs, input size x (end - begin), column-major
float32[] actions                 # raw actions, action size x (end - begin)
float32[] log_probs
float32[] values
float32[] next_values
float32[] rewards
float32[] env_rewards
uint8[] terminated
uint8[] truncated
int32[] discrete_states
int64[] episode_ids
float64[] pair_alpha
float64[] observations            # the observations the normaliser took (observation size x steps; empty without normalisation)
float64[] state_observations      # tabular multipliers: observation size x len(states)
int32[] states                    # ... and each one's discrete state
# Last batch of the slice only:
FinishedEpisode[] finished
float64[] metric_sums
int32 divergences
