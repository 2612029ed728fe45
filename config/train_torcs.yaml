# trainer_node private parameters: RCBC on TORCS (paper section 4.3) from the expert's
# demonstration (vehicle/state + vehicle/command, paired by rcbc_ros::readVehicleBag).
#   roslaunch rcbc train.launch                                   (this file: RCBC)
#   roslaunch rcbc train.launch algorithm:=ppo name:=trainer_ppo port:=3151
#   roslaunch rcbc train.launch algorithm:=constrain2 name:=trainer_c2 port:=3152
# The baselines use the same file (same network, PPO settings, episodes and budget); each
# algorithm reads its own section. The env starts its own TORCS in console mode
# (rcbc::envs::makeEnv "torcs"): concurrent trainers need distinct ports.
# Measured choices (README "Driving reproduction", tuning log in the notes):
env: torcs
# Episodes of a fixed time (4000 steps = 80 s), not of one lap: the reward is ~speed per
# 20 ms step, so a one-lap episode returns ~ lap length / 0.02 s at ANY speed and the
# constraint E[return] >= R_hat would not ask for speed; over a fixed time it does. 4000, not
# 3000: PPO laps in ~52 s, the demonstrator in 60 s, and 3000 steps left the lap's last part
# unseen by slower policies.
env_options: {track: g-track-1, max_laps: 0, max_steps: 4000, port: 3001}
algorithm: rcbc
# 3 laps of the fast expert (config/expert_driver_fast.yaml): 34.4 m/s, 8261 pairs.
demonstrations: [bags/torcs_expert_demo.bag]
state_topic: vehicle/state
command_topic: vehicle/command
pairing_tolerance: 0.02     # s: one control tick
# 500 x 2048 = 1.02M env steps: PPO (seed 1) drives a deterministic lap from ~1M steps on
# (before, it leaves the track at the hairpin ~1.1 km after the start).
iterations: 500
checkpoint_every: 50
# Every method: a deterministic 4000-step episode every 10 iterations (each alpha of an
# alpha-conditioned run), the best evaluated checkpoint kept as RUN_best.ckpt (the rule:
# include/rcbc/rl/checkpoint_selection.h). PPO's ability to pass the hairpin comes and goes
# between iterations; its best evaluated checkpoint laps where its final one may not.
eval_every: 10
alpha_min: 0.0
alpha_max: 1.0
trainer:
  seed: 1
  policy: {hidden_sizes: [64, 64], activation: tanh}
  # SB3's PPO defaults but gamma 0.995: the hairpin ~1.1 km after the start needs braking about
  # 3-4 s (150-200 steps) ahead, beyond gamma 0.99's horizon of ~100 steps. With 0.99 PPO lapped
  # on seeds 1 and 2 at one checkpoint each (of 20, every 25 iterations) and on seed 3 at none (of
  # 50, every 10); with 0.995 its best evaluated checkpoint laps on each of seeds 1-3 (iterations
  # 280, 480, 360 of 500).
  ppo: {steps_per_iteration: 2048, minibatch_size: 64, epochs: 10, learning_rate: 0.0003,
        gamma: 0.995, normalize_rewards: true}
  # R_max = 140000: PPO's 4000-step return driven deterministically (139-146k over seeds 1-3);
  # alpha = 0.95: R_hat = 133000, above the demonstration's own 129.9k, so behaviour cloning alone
  # does not meet it and the reward term has to add speed. At 0.9 (R_hat 126000) cloning met it,
  # lambda stayed near 0 and RCBC drove 0.2 % slower than the expert (seed 1); at 0.95 the best
  # evaluated checkpoints of seeds 1 and 2 return 133.5k and 133.0k, 2.7 % and 1.1 % faster than
  # the 0.9 one over the 4000 steps. lambda starts at 0 (pure behaviour cloning,
  # weight 1/(1+lambda)) and rises by 0.05 per unit of relative violation per iteration: a
  # faster rule (0.2) reached lambda 4-6 while BC was still learning to drive and ended
  # PPO-like, off the track.
  # bc_min_std 0.1: the BC NLL sees a std of at least 0.1 (action units). Without the floor,
  # cloning the deterministic expert shrank the std to ~0.003 (entropy -9.3): the reward term
  # had nothing to explore with and RCBC ended 1.3 % slower than the expert, 0.1 % under R_hat.
  # With it (seed 1) 35.96 m/s and return 136.5k at 500 iterations; 0.05 was too small (32.9 m/s).
  rcbc: {alpha: 0.95, r_max: 140000, bc_minibatch_size: 64, bc_min_std: 0.1,
         lagrange: {initial: 0.0, learning_rate: 0.05}}
  # Constrain2 (Eq. 8): mean BC NLL <= epsilon. The paper's 1e-10 is met here as soon as the
  # Gaussian's std shrinks (its NLL goes negative; it is not a KL >= 0), then mu -> 0 and
  # Constrain2 is plain PPO (measured). -20 lies below any NLL reached (about -9): never met,
  # mu only grows, as with the paper's KL bound.
  constrain2: {epsilon: -20.0, bc_minibatch_size: 64}
