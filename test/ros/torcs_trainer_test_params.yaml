# trainer_node parameters shared by the TORCS trainer rostests: RCBC on TORCS (console mode,
# started by the env) from the shipped expert demonstration, with short iterations (256 steps,
# one epoch: well under a second each) and no end, so a test can act while it trains.
# TorcsEnv needs a fixed SCR port (its launcher takes no "any free port"): each test sets its
# own ~env_options/port in 3900..3999, away from bridges (3001, or kernel-chosen ephemeral
# ports with port:=0).
env: torcs
algorithm: rcbc
demonstrations: [bags/torcs_expert_demo.bag]
iterations: 0
checkpoint_every: 0
alpha_min: 0.2
alpha_max: 0.9
trainer:
  seed: 5
  policy: {hidden_sizes: [32, 32], normalize_observations: false}
  ppo: {steps_per_iteration: 256, minibatch_size: 128, epochs: 1, learning_rate: 0.001}
  rcbc: {alpha: 0.6, r_max: 1000, bc_minibatch_size: 64}
