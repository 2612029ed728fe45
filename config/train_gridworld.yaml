# trainer_node private parameters: RCBC on the paper's Grid-World (section 4.1).
#   roslaunch rcbc train.launch config:=gridworld
# README: "trainer_node". Trainer options (~trainer) are rcbc::rl::setTrainerOption's dotted
# keys written as YAML maps (see include/rcbc/rl/trainer_options.h); the same settings as
# config/experiments/gridworld.yaml.
env: gridworld
env_options: {layout: config/gridworld/two_doors.txt}
algorithm: rcbc                       # ppo, ppo_rs, ppo_gail, rcbc or constrain2
demonstrations: [bags/gridworld_demo.bag]   # Transition bags (paths or globs, relative to the package)
transition_topic: demonstration
iterations: 150                       # 0: until Ctrl-C
checkpoint_every: 10
alpha_min: 0.0                        # ~set_alpha accepts alpha in [alpha_min, alpha_max]
alpha_max: 1.0
trainer:
  seed: 1
  # One-hot observations: the network is a table in disguise; no normaliser needed.
  policy: {hidden_sizes: [64], activation: tanh, normalize_observations: false}
  ppo: {steps_per_iteration: 512, minibatch_size: 64, epochs: 4, learning_rate: 0.003,
        gamma: 0.96, gae_lambda: 0.95, entropy_coef: 0.03}
  # Discounted episode return >= alpha * r_max, r_max = 100 * 0.96^17 (the optimal path's
  # discounted return); tabular lambda(s) from 10; BC label smoothing 0.05. Why: comments of
  # config/experiments/gridworld.yaml and config/gridworld/two_doors.txt.
  rcbc: {alpha: 0.6, r_max: 49.96, multiplier: tabular, estimate: discounted_episode_return,
         lagrange: {initial: 10, learning_rate: 10}, bc_label_smoothing: 0.05}
