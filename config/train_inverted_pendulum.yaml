# trainer_node private parameters: RCBC on InvertedPendulum (paper section 4.2): hold the cart
# at x = +0.5 from one demonstration while keeping the pole up (return >= alpha * 1000).
#   roslaunch rcbc train.launch config:=inverted_pendulum
# The demonstration bag is made by
#   rosrun rcbc rcbc_record_demo config/experiments/inverted_pendulum_demo.yaml
# Same trainer settings as config/experiments/inverted_pendulum.yaml. README: "trainer_node".
env: inverted_pendulum
env_options: {target: 0.5}
algorithm: rcbc
demonstrations: [bags/inverted_pendulum_demo.bag]
transition_topic: demonstration
iterations: 40
checkpoint_every: 10
alpha_min: 0.0
alpha_max: 1.0
trainer:
  seed: 1
  policy: {hidden_sizes: [64, 64], activation: tanh}
  ppo: {steps_per_iteration: 2048, minibatch_size: 256, epochs: 4, learning_rate: 0.001,
        normalize_rewards: true}
  # R_max = 1000 (1000 steps alive); alpha 0.95: R_hat = 950, the "solved" level.
  rcbc: {alpha: 0.95, r_max: 1000, bc_minibatch_size: 64}
  constrain2: {epsilon: 1.0e-10, bc_minibatch_size: 64}
