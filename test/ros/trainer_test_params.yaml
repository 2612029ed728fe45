# trainer_node parameters shared by the trainer rostests: RCBC on Grid-World with small,
# fast iterations (a few ms each) and no end, so a test can act while it trains.
env: gridworld
env_options: {layout: config/gridworld/two_doors.txt}
algorithm: rcbc
demonstrations: [bags/gridworld_demo.bag]
iterations: 0
checkpoint_every: 0
alpha_min: 0.0
alpha_max: 1.0
trainer:
  seed: 3
  policy: {hidden_sizes: [16], normalize_observations: false}
  ppo: {steps_per_iteration: 1024, minibatch_size: 64, epochs: 2, learning_rate: 0.003}
  rcbc: {alpha: 0.6, r_max: 100, multiplier: tabular}
