# The alpha frontier on Grid-World: ONE alpha-conditioned RCBC policy against the three fixed-alpha ones
# of Figure 2 (alpha 0.4: the demonstration to +50; 0.6 and 0.8: the lower door to +100).
#   rosrun rcbc rcbc_experiment config/experiments/gridworld_frontier.yaml
#   scripts/plot_frontier results/gridworld_frontier --gridworld --check
# Every setting as in gridworld.yaml (see the reasons there). The conditioned policy sees alpha
# as an input; each episode draws alpha uniformly from [0.4, 0.8] (alpha_uniform) against its own
# threshold alpha * R_max, and lambda is tabular per (alpha bin, cell), the bins being the listed
# alphas. Drawing from the list alone gave 3/5 seeds (not 4/5) through the lower door at 0.6 and 0.8.
name: gridworld_frontier
env: {name: gridworld, layout: config/gridworld/two_doors.txt}
demonstrations: {bag: bags/gridworld_demo.bag}
seeds: [1, 2, 3, 4, 5]
iterations: 150
evaluation: {episodes: 1, max_steps: 60, alphas: [0.4, 0.6, 0.8]}
common:
  policy: {hidden_sizes: [64], activation: tanh, normalize_observations: false}
  ppo: {steps_per_iteration: 512, minibatch_size: 64, epochs: 4, learning_rate: 0.003,
        gamma: 0.96, gae_lambda: 0.95, entropy_coef: 0.03}
  rcbc: {r_max: 49.96, multiplier: tabular, estimate: discounted_episode_return,
         lagrange: {initial: 10, learning_rate: 10}, bc_label_smoothing: 0.05}
methods:
  - {name: rcbc_conditioned, algorithm: rcbc, iterations: 300, policy: {alpha_conditioned: true},
     rcbc: {alpha_samples: [0.4, 0.6, 0.8], alpha_uniform: true}}
  - {name: rcbc_a0.4, algorithm: rcbc, rcbc: {alpha: 0.4}}
  - {name: rcbc_a0.6, algorithm: rcbc, rcbc: {alpha: 0.6}}
  - {name: rcbc_a0.8, algorithm: rcbc, rcbc: {alpha: 0.8}}
