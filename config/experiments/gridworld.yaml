# Grid-World reproduction of the paper's section 4.1 (Figure 2).
#   rosrun rcbc rcbc_experiment config/experiments/gridworld.yaml   (or scripts/demo)
#   scripts/plot_results results/gridworld --check
# Why these settings: config/gridworld/two_doors.txt (layout, discount, thresholds).
#
# Layout: keys of rcbc_experiment
#   name, env {name, <env options>}, demonstrations {bag, topic, variants [{name, negate}]},
#   seeds, iterations, evaluation {every, episodes, max_steps, alphas},
#   common: trainer options shared by every method (see rcbc/rl/trainer_options.h),
#   methods: [{name, <trainer options>, pretrained: <method whose checkpoint it corrects>,
#              iterations: <this method's own budget>}]
#   evaluation.alphas: frontier.csv, an alpha-conditioned policy evaluated at each
#   alpha and a fixed-alpha RCBC policy at its own (scripts/plot_frontier).
name: gridworld
env: {name: gridworld, layout: config/gridworld/two_doors.txt}
demonstrations: {bag: bags/gridworld_demo.bag}
seeds: [1, 2, 3, 4, 5]
iterations: 150
evaluation: {episodes: 1, max_steps: 60}
common:
  # One-hot observations: the network is a table in disguise; no normaliser needed.
  policy: {hidden_sizes: [64], activation: tanh, normalize_observations: false}
  # gamma 0.96: each step beyond the shortest path costs 4 % of the return, which is what
  # makes PPO prefer the 18-step upper route to the 20-step lower one and what lets alpha
  # decide how far RCBC follows the demonstration. entropy 0.03: exploration enough to find
  # +100 from the lower region under RCBC.
  ppo: {steps_per_iteration: 512, minibatch_size: 64, epochs: 4, learning_rate: 0.003,
        gamma: 0.96, gae_lambda: 0.95, entropy_coef: 0.03}
  # Constraint: discounted episode return sum_t 0.96^t r_t (same gamma) >= alpha * r_max,
  # r_max = 100 * 0.96^17 = 49.96, the discounted return of the optimal (18-step) path.
  # lambda(s) per cell (tabular), starting at 10 (PPO-dominated: the agent explores and
  # learns the map first, then lambda falls where the constraint holds and the policy
  # follows the demonstration there); lr 10 per unit of C / r_max.
  # bc_label_smoothing 0.05: the BC term cannot collapse the policy onto the demonstration
  # (without it BC NLL reached 1e-4 in 10 iterations and exploration stopped).
  rcbc: {r_max: 49.96, multiplier: tabular, estimate: discounted_episode_return,
         lagrange: {initial: 10, learning_rate: 10}, bc_label_smoothing: 0.05}
methods:
  - {name: ppo, algorithm: ppo}
  - {name: rcbc_a0.4, algorithm: rcbc, rcbc: {alpha: 0.4}}
  - {name: rcbc_a0.6, algorithm: rcbc, rcbc: {alpha: 0.6}}
  - {name: rcbc_a0.8, algorithm: rcbc, rcbc: {alpha: 0.8}}
  # Model correction (Eq. 7): start from each seed's PPO checkpoint; with the discounted
  # episode-return estimate R_hat = alpha * V_old(s0), the PPO critic's value of the start
  # (about 49.96 when it has converged), i.e. Eq. 7 at the episode's first pair.
  - {name: correct_a0.4, algorithm: rcbc, pretrained: ppo, rcbc: {alpha: 0.4}}
  - {name: correct_a0.6, algorithm: rcbc, pretrained: ppo, rcbc: {alpha: 0.6}}
  - {name: correct_a0.8, algorithm: rcbc, pretrained: ppo, rcbc: {alpha: 0.8}}
