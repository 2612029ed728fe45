# InvertedDoublePendulum reproduction of the paper's section 4.2 (Figure 4): hold the cart at
# x = +0.3, a position the reward (alive bonus minus tip-height and velocity penalties) hardly
# mentions (its 0.01 x_tip^2 term prefers the centre), from ONE demonstration.
#   rosrun rcbc rcbc_experiment config/experiments/inverted_double_pendulum.yaml
#   scripts/plot_results results/inverted_double_pendulum
# The demonstration: bags/inverted_double_pendulum_demo.bag, made by
#   rosrun rcbc rcbc_record_demo config/experiments/inverted_double_pendulum_demo.yaml
# Layout: see gridworld.yaml.
name: inverted_double_pendulum
env: {name: inverted_double_pendulum, target: 0.3}
demonstrations:
  bag: bags/inverted_double_pendulum_demo.bag
  # noisy: the paper's 50 random pairs with negated actions (seeded, made at load time).
  variants: [{name: clean, negate: 0}, {name: noisy, negate: 50}]
seeds: [1, 2, 3, 4, 5]
# 160 x 2048 = 328k env steps per run: what fits the session on this shared machine
# (PPO typically needs ~1M steps for 9000 here; the baselines' end points are reported as is).
iterations: 160
evaluation: {every: 4, episodes: 2, max_steps: 1000}
common:
  policy: {hidden_sizes: [64, 64], activation: tanh}
  # The InvertedPendulum settings (see inverted_pendulum.yaml).
  ppo: {steps_per_iteration: 2048, minibatch_size: 256, epochs: 4, learning_rate: 0.001,
        normalize_rewards: true}
  # R_max = 9350: about the largest return (1000 steps of at most ~9.35; the demonstration has
  # 9331). alpha = 0.88 (R_hat = 8228): above the 8000 the result must keep, below the demo.
  # Unlike the single pendulum, behaviour cloning alone does not balance the double pendulum
  # (seed 1: return < 1100 for 40 iterations with lambda < 3.6), so PPO must dominate first and
  # the BC term take over only once the return holds; the threshold then matters, because
  # lambda settles where the return sits near R_hat. A plain gradient step on lambda is too
  # slow for that here (seed 1, lr 0.2: lambda 9.3 by iteration 58 and falling 0.03 per
  # iteration), so the multiplier is the PID Lagrangian: lambda = max(0, kp * violation + I),
  # violation = (R_hat - return) / R_max, I += ki * violation. kp = 20: lambda ~ 18 (PPO
  # weight 0.95) while the poles fall, 0 (pure BC) once the return is ~300 above R_hat.
  # bc_trim 3: a trimmed BC NLL (a demonstrated pair more than 3 policy standard deviations from
  # the policy mean is left out of that minibatch's BC term). Without it the noisy demonstration's
  # 50 negated actions widen the Gaussian through the NLL, the stochastic training episodes then
  # fall although the mean action balances, the constraint (from those episodes) stays violated,
  # lambda stays at 13-18 and the BC pull towards x = +0.3 stays weak (noisy: distance 0.194 at 160
  # iterations without the trim, 0.056 with it; clean 0.046 -> 0.039). Estimating the constraint
  # from deterministic rollouts instead (rcbc.estimate deterministic_return) was tried and did not
  # help (noisy 0.265).
  rcbc: {r_max: 9350, alpha: 0.88, bc_minibatch_size: 64, bc_trim: 3,
         lagrange: {update: pid, initial: 0, kp: 20, ki: 0.05, kd: 0}}
  constrain2: {epsilon: 1.0e-10, bc_minibatch_size: 64}
methods:
  - {name: rcbc, algorithm: rcbc}
  # The demonstrator's shaping, 2 * max(0, 1 - |x - 0.3| / 0.3) per step (the alive reward is
  # ~9.3 per step): dense, a gradient toward the target from the first step.
  - {name: ppo_rs, algorithm: ppo_rs, shaping: {metric: distance_to_target, weight: 2.0, scale: 0.3}}
  - {name: ppo_gail, algorithm: ppo_gail}
  # Constrain2 (Eq. 8): BC NLL <= epsilon = 1e-10, the paper's value.
  - {name: constrain2, algorithm: constrain2}
  - {name: ppo, algorithm: ppo}
