# trainer_node private parameters: RCBC on TORCS (paper section 4.3) from the expert's
# demonstration (vehicle/state + vehicle/command, paired by rcbc_ros::readVehicleBag).
#   roslaunch rcbc train.launch config:=torcs
# The env starts its own TORCS in console mode (rcbc::envs::makeEnv "torcs").
# NOT TUNED YET: the settings below are a starting point, not a measured reproduction.
env: torcs
# Episodes of a fixed time (3000 steps = 60 s), not of one lap: the reward is ~speed per
# 20 ms step, so a one-lap episode returns ~ lap length / 0.02 s at ANY speed and the
# constraint E[return] >= R_hat would not ask for speed; over a fixed time it does.
env_options: {track: g-track-1, max_laps: 0, max_steps: 3000, port: 3001}
algorithm: rcbc
demonstrations: [bags/torcs_expert_demo.bag]
state_topic: vehicle/state
command_topic: vehicle/command
pairing_tolerance: 0.02     # s: one control tick
iterations: 100
checkpoint_every: 5
alpha_min: 0.0
alpha_max: 1.0
trainer:
  seed: 1
  policy: {hidden_sizes: [64, 64], activation: tanh}
  ppo: {steps_per_iteration: 2048, minibatch_size: 64, epochs: 10, learning_rate: 0.0003,
        normalize_rewards: true}
  # R_max: 3000 steps at ~30 m/s on the axis (a guess of the car's sustainable speed here).
  rcbc: {alpha: 0.8, r_max: 90000, bc_minibatch_size: 64}
