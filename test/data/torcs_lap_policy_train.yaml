# trainer_node parameters that made test/data/torcs_lap_policy.ckpt (see README.md here):
# behaviour cloning of the expert's demonstration on TORCS. RCBC with alpha 0 and the
# multiplier pinned at lambda = 0 is pure behaviour cloning (Eq. 6: weight 1/(lambda+1) = 1 on
# the BC term, lambda/(lambda+1) = 0 on the reward term); the env rollouts only train the critic
# and report progress. Observations are TorcsEnv's already-scaled ones (no running normaliser,
# whose statistics would come from the rollouts, not the demonstration).
env: torcs
env_options: {track: g-track-1, max_laps: 1, max_steps: 4000, port: 3931}
algorithm: rcbc
demonstrations: [bags/torcs_expert_demo.bag]
iterations: 40
checkpoint_every: 0
run_name: torcs_lap_policy
trainer:
  seed: 1
  policy: {hidden_sizes: [64, 64], activation: tanh, normalize_observations: false, initial_log_std: -1.0}
  ppo: {steps_per_iteration: 2048, minibatch_size: 64, epochs: 10, learning_rate: 0.001}
  rcbc: {alpha: 0.0, r_max: 1.0, bc_minibatch_size: 256, lagrange: {initial: 0.0, learning_rate: 0.0}}
