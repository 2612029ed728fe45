# The InvertedDoublePendulum demonstrator (paper section 4.2): PPO with reward shaping (PPO+RS)
# trained until a deterministic rollout holds the cart at the target x = +0.3; that ONE
# trajectory is the demonstration. Regenerate bags/inverted_double_pendulum_demo.bag with
#   rosrun rcbc rcbc_record_demo config/experiments/inverted_double_pendulum_demo.yaml
# Layout: rcbc_experiment's (see gridworld.yaml) with one method, plus `demo` (see
# src/tools/rcbc_record_demo.cpp).
name: inverted_double_pendulum_demo
env: {name: inverted_double_pendulum, target: 0.3}
seeds: [1]
iterations: 400
common:
  policy: {hidden_sizes: [64, 64], activation: tanh}
  # normalize_rewards: without it PPO+RS reaches 1000 and then collapses on most seeds.
  ppo: {steps_per_iteration: 2048, minibatch_size: 64, epochs: 10, learning_rate: 0.0003,
        normalize_rewards: true}
methods:
  # Bonus 2 * max(0, 1 - d / 0.3) per step (the alive reward is ~9.3 per step): 0 at the
  # centre of the rail, where every episode starts.
  - {name: ppo_rs, algorithm: ppo_rs, shaping: {metric: distance_to_target, weight: 2.0, scale: 0.3}}
demo:
  output: bags/inverted_double_pendulum_demo.bag
  # The constraint the experiment's RCBC uses (R_max = 9350, about the largest return:
  # 1000 steps of ~9.35; alpha = 0.9, R_hat = 8415), and the behaviour we want shown: the
  # mean distance to the target over the episode (the drive from x = 0 included) below 0.05.
  alpha: 0.9
  r_max: 9350
  max_distance: 0.05
  metric: distance_to_target
  attempts: 3
  check_every: 5
  max_steps: 1000
