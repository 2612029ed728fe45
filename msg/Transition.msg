# Generic demonstration record for non-vehicle environments (Grid-World, MuJoCo).
# One message per environment step; an episode ends with done = true.
Header header
float32[] observation   # the environment's observation before the action
float32[] action        # the action taken (continuous: raw values; discrete: one element, the index)
float32 reward          # reward received for this step
bool done               # true on the last step of an episode
