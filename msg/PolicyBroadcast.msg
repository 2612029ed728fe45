# Published (latched) by trainer_node on ~policy at the start of every iteration when it has
# remote rollout workers: the policy to collect with and which worker collects which steps.
# The policy's layout (network sizes, spaces) comes once, in the JoinRollout answer.
Header header
uint64 session                    # this trainer process (a new one means: join again)
uint64 version                    # the policy version; slices collected with it carry it back
float64 alpha                     # the policy input's alpha
float32[] parameters              # the flat parameter vector (actor | log_std | critic)
float64 normalizer_count          # observation normaliser statistics (Welford count, mean, M2)
float64[] normalizer_mean
float64[] normalizer_m2
bool record_observation_states    # tabular multipliers: send the discrete state of each observation
int32[] workers                   # the workers asked for a slice this iteration (~index)
int32[] slice_begin               # each one's steps [begin, end) of the iteration
int32[] slice_end
