# The alpha frontier on InvertedPendulum: ONE alpha-conditioned RCBC policy against five fixed-alpha ones,
# alpha in {0.2, 0.4, 0.6, 0.8, 1.0} (R_hat = alpha * 1000), clean demonstration.
#   rosrun rcbc rcbc_experiment config/experiments/inverted_pendulum_frontier.yaml
#   scripts/plot_results --frontier results/inverted_pendulum_frontier
# Everything else as in inverted_pendulum.yaml (the section 4.2 settings). frontier.csv holds,
# per run and alpha, the deterministic evaluation at that alpha (return, distance to target).
name: inverted_pendulum_frontier
env: {name: inverted_pendulum, target: 0.5}
demonstrations:
  bag: bags/inverted_pendulum_demo.bag
  variants: [{name: clean, negate: 0}]
seeds: [1, 2, 3, 4, 5]
iterations: 40
evaluation: {episodes: 2, max_steps: 1000, alphas: [0.2, 0.4, 0.6, 0.8, 1.0]}
common:
  policy: {hidden_sizes: [64, 64], activation: tanh}
  ppo: {steps_per_iteration: 2048, minibatch_size: 256, epochs: 4, learning_rate: 0.001,
        normalize_rewards: true}
  # lambda learning rate 0.05 (section 4.2 uses 0.2), for every run here: with 0.2 the conditioned
  # policy's high-alpha multipliers rose while BC was still learning to balance (each lambda_k sees
  # only the episodes drawn with its alpha) and the PPO term they switched on loosened the fit at
  # every alpha: 18-48 % farther from the target than the fixed-alpha policies at alpha 0.2-0.6.
  # With 0.05 all five seeds end at 0.019-0.022. The fixed-alpha runs use the same rate (at alpha
  # <= 0.6 they are unchanged, lambda stays ~0; at 0.8 and 1.0 they end nearer the target).
  rcbc: {r_max: 1000, alpha: 0.5, bc_minibatch_size: 64, lagrange: {initial: 0, learning_rate: 0.05}}
methods:
  # alpha is drawn per episode uniformly from [0.2, 1.0] (alpha_uniform); the policy and critic see
  # it as an input, each episode is held to its own threshold alpha * R_max, and each listed alpha
  # is a multiplier bin (lambda_k, updated by the draws nearest to it). From the list alone: the
  # same frontier within 3 % (0.0193-0.0209).
  # The same 40 iterations as each fixed-alpha run (5x cheaper than the five together). Tried with
  # lambda rate 0.2: 80 iterations (0.040-0.075 at every alpha), bc_minibatch_size 320 (+9 to +19 %
  # at alpha 0.2-0.6); with 0.05, bc_minibatch_size 320 made it worse (+59 %, +105 % at 0.4, 0.6).
  - {name: rcbc_conditioned, algorithm: rcbc, policy: {alpha_conditioned: true},
     rcbc: {alpha_samples: [0.2, 0.4, 0.6, 0.8, 1.0], alpha_uniform: true}}
  - {name: rcbc_a0.2, algorithm: rcbc, rcbc: {alpha: 0.2}}
  - {name: rcbc_a0.4, algorithm: rcbc, rcbc: {alpha: 0.4}}
  - {name: rcbc_a0.6, algorithm: rcbc, rcbc: {alpha: 0.6}}
  - {name: rcbc_a0.8, algorithm: rcbc, rcbc: {alpha: 0.8}}
  - {name: rcbc_a1.0, algorithm: rcbc, rcbc: {alpha: 1.0}}
