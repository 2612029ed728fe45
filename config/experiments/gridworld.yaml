# Grid-World reproduction of the paper's section 4.1 (Figure 2).
#   rosrun rcbc rcbc_experiment config/experiments/gridworld.yaml   (or scripts/demo)
#   scripts/plot_results results/gridworld --check
#
# Layout: keys of rcbc_experiment
#   name, env {name, <env options>}, demonstrations {bag, topic, variants [{name, negate}]},
#   seeds, iterations, evaluation {every, episodes, max_steps},
#   common: trainer options shared by every method (see rcbc/rl/trainer_options.h),
#   methods: [{name, <trainer options>, pretrained: <method whose checkpoint it corrects>}]
name: gridworld
env: {name: gridworld, layout: config/gridworld/two_doors.txt}
demonstrations: {bag: bags/gridworld_demo.bag}
seeds: [1, 2, 3, 4, 5]
iterations: 60
evaluation: {episodes: 1, max_steps: 40}
common:
  # One-hot observations: the network is a table in disguise; no normaliser needed.
  policy: {hidden_sizes: [64], activation: tanh, normalize_observations: false}
  ppo: {steps_per_iteration: 512, minibatch_size: 64, epochs: 4, learning_rate: 0.003,
        gamma: 0.99, gae_lambda: 0.95, entropy_coef: 0.01}
  # R_max = 100, the largest return (the +100 goal), as in the paper: threshold = alpha * 100.
  rcbc: {r_max: 100, multiplier: tabular}
methods:
  - {name: ppo, algorithm: ppo}
  - {name: rcbc_a0.4, algorithm: rcbc, rcbc: {alpha: 0.4}}
  - {name: rcbc_a0.6, algorithm: rcbc, rcbc: {alpha: 0.6}}
  - {name: rcbc_a0.8, algorithm: rcbc, rcbc: {alpha: 0.8}}
  # Model correction (Eq. 7): start from each seed's PPO checkpoint, R_hat = alpha * Q_old.
  - {name: correct_a0.4, algorithm: rcbc, pretrained: ppo, rcbc: {alpha: 0.4}}
  - {name: correct_a0.6, algorithm: rcbc, pretrained: ppo, rcbc: {alpha: 0.6}}
  - {name: correct_a0.8, algorithm: rcbc, pretrained: ppo, rcbc: {alpha: 0.8}}
