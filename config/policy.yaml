# policy_node private parameters (README: "policy_node"). drive.launch sets ~policy.
state_topic: vehicle/state            # subscribes: rcbc/VehicleState
command_topic: vehicle/command        # publishes: one rcbc/VehicleCommand per state
checkpoint_topic: /trainer/checkpoint # hot reload: a checkpoint path announced here is driven with at once ("" = off)
deterministic: true                   # mean action; false samples from the policy's Gaussian
seed: 1                               # sampling RNG when deterministic is false
status_period: 1.0                    # s (wall) between ~status messages (also sent on every change)
# alpha: 0.8                          # initial alpha for an alpha-conditioned checkpoint (default: the checkpoint's)
# policy_library:                     # fixed-alpha checkpoints; ~set_alpha switches to the nearest trained alpha
#   - /path/rcbc_torcs_a0.6.ckpt
#   - /path/rcbc_torcs_a0.8.ckpt
