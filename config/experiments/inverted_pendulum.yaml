# InvertedPendulum reproduction of the paper's section 4.2 (Figure 3): hold the cart at
# x = +0.5, a position the reward (+1 per step alive) never mentions, from ONE demonstration.
#   rosrun rcbc rcbc_experiment config/experiments/inverted_pendulum.yaml
#   scripts/plot_results results/inverted_pendulum
# The demonstration: bags/inverted_pendulum_demo.bag, made by
#   rosrun rcbc rcbc_record_demo config/experiments/inverted_pendulum_demo.yaml
# Layout: see gridworld.yaml.
name: inverted_pendulum
env: {name: inverted_pendulum, target: 0.5}
demonstrations:
  bag: bags/inverted_pendulum_demo.bag
  # noisy: the paper's 50 random pairs with negated actions (seeded, made at load time).
  variants: [{name: clean, negate: 0}, {name: noisy, negate: 50}]
seeds: [1, 2, 3, 4, 5]
iterations: 40
# Deterministic evaluation (2 episodes) after every iteration: the curves and "env steps to
# reach distance < 0.1" use it.
evaluation: {every: 1, episodes: 2, max_steps: 1000}
common:
  policy: {hidden_sizes: [64, 64], activation: tanh}
  # Fewer, larger minibatches than SB3's 10 x 64 (same samples per update, a quarter of the
  # passes, 4x the rate): the whole 5 x 2 x 5 experiment must fit in 10 minutes on 2 cores.
  # normalize_rewards: PPO+RS holds 1000 only with it (without, it collapses after reaching 1000).
  ppo: {steps_per_iteration: 2048, minibatch_size: 256, epochs: 4, learning_rate: 0.001,
        normalize_rewards: true}
  # R_max = 1000: the largest return (1000 steps alive, +1 each).
  # alpha = 0.5 (R_hat = 500): the demonstration (return 1000) satisfies it with margin, and the
  # margin is what brings lambda down once the policy balances: the normalised constraint of a
  # policy at 1000 is (1000 - R_hat) / R_max = 1 - alpha. With alpha = 0.95 it is only +0.05
  # against about -0.95 while the pole still falls, so lambda climbs for ~12 iterations and then
  # takes ~60 to come back; meanwhile the PPO term (weight lambda/(1+lambda)), whose normalised
  # advantages are pure noise once every episode lasts 1000 steps, walks the cart back to the
  # centre (seed 1, 40 iterations: final distance 0.49 clean, 0.37 noisy; alpha = 0.5: 0.02).
  # lambda starts at 0 (pure behaviour cloning; it rises only while the return is below 500),
  # learning rate 0.2 per unit of normalised violation.
  # The constraint (threshold, C) is reported for every method.
  rcbc: {r_max: 1000, alpha: 0.5, bc_minibatch_size: 64, lagrange: {initial: 0, learning_rate: 0.2}}
  constrain2: {epsilon: 1.0e-10, bc_minibatch_size: 64}
methods:
  - {name: rcbc, algorithm: rcbc}
  # The demonstrator's shaping, 1 * max(0, 1 - |x - 0.5| / 0.5) per step: dense, so PPO+RS gets
  # a gradient toward the target from the first step. (A bonus only near the target, scale 0.1,
  # never reached d < 0.1 in 30 iterations on seeds 2 and 3: the dense one is the strong baseline.)
  - {name: ppo_rs, algorithm: ppo_rs, shaping: {metric: distance_to_target, weight: 1.0, scale: 0.5}}
  - {name: ppo_gail, algorithm: ppo_gail}
  # Constrain2 (Eq. 8): BC NLL <= epsilon = 1e-10, the paper's value (never met: mu only grows).
  - {name: constrain2, algorithm: constrain2}
  - {name: ppo, algorithm: ppo}
