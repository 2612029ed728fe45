# The InvertedPendulum demonstrator (paper section 4.2): PPO with reward shaping (PPO+RS)
# trained until a deterministic rollout holds the cart at the target x = +0.5; that ONE
# trajectory is the demonstration. Regenerate bags/inverted_pendulum_demo.bag with
#   rosrun rcbc rcbc_record_demo config/experiments/inverted_pendulum_demo.yaml
# Layout: rcbc_experiment's (see gridworld.yaml) with one method, plus `demo` (see
# src/tools/rcbc_record_demo.cpp).
name: inverted_pendulum_demo
env: {name: inverted_pendulum, target: 0.5}
seeds: [1]
iterations: 150
common:
  policy: {hidden_sizes: [64, 64], activation: tanh}
  # normalize_rewards: without it PPO+RS reaches 1000 and then collapses on most seeds.
  ppo: {steps_per_iteration: 2048, minibatch_size: 64, epochs: 10, learning_rate: 0.0003,
        normalize_rewards: true}
methods:
  # Bonus 1 * max(0, 1 - d / 0.5) per step: as large as the alive reward at the target,
  # 0 at the centre of the rail, where every episode starts.
  - {name: ppo_rs, algorithm: ppo_rs, shaping: {metric: distance_to_target, weight: 1.0, scale: 0.5}}
demo:
  output: bags/inverted_pendulum_demo.bag
  # The constraint the experiment's RCBC uses (R_max = 1000, the longest episode's return;
  # alpha = 0.95, the "solved" level 950), and the behaviour we want shown: the mean distance
  # to the target over the episode (the drive from x = 0 included) below 0.02.
  alpha: 0.95
  r_max: 1000
  max_distance: 0.02
  metric: distance_to_target
  attempts: 3
  check_every: 5
  max_steps: 1000
