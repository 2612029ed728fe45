# Published by policy_node on ~status (latched): on every policy or alpha change and every
# ~status_period seconds.
Header header
string policy_id              # checkpoint file in use (path as loaded)
float64 alpha                 # alpha in use (fed to an alpha-conditioned network, else the trained alpha)
bool alpha_conditioned        # true: ~set_alpha switches behaviour at once
float64[] available_alphas    # fixed-alpha checkpoints of ~policy_library (empty without a library)
uint64 commands               # commands published since start
uint64 rejected_states        # states that could not be turned into an observation (answered with a brake command)
float64 inference_time_us     # mean policy evaluation time per state since the last status (microseconds)
float64 max_inference_time_us # largest one since the last status
