# trainer_node private parameters: RCBC on InvertedDoublePendulum (paper section 4.2): cart
# at x = +0.3 from one demonstration, return >= alpha * R_max.
#   roslaunch rcbc train.launch config:=inverted_double_pendulum
# The demonstration bag is made by
#   rosrun rcbc rcbc_record_demo config/experiments/inverted_double_pendulum_demo.yaml
# README: "trainer_node".
env: inverted_double_pendulum
env_options: {target: 0.3}
algorithm: rcbc
demonstrations: [bags/inverted_double_pendulum_demo.bag]
transition_topic: demonstration
iterations: 200
checkpoint_every: 20
alpha_min: 0.0
alpha_max: 1.0
trainer:
  seed: 1
  policy: {hidden_sizes: [64, 64], activation: tanh}
  ppo: {steps_per_iteration: 2048, minibatch_size: 256, epochs: 4, learning_rate: 0.0003,
        normalize_rewards: true}
  # As the demonstrator's constraint (config/experiments/inverted_double_pendulum_demo.yaml):
  # R_max = 9350 (1000 steps of ~9.35), alpha 0.9: R_hat = 8415.
  rcbc: {alpha: 0.9, r_max: 9350, bc_minibatch_size: 64}
