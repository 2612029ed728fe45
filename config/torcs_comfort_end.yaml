# The comfort end of TORCS (trainer_node parameters over config/train_torcs.yaml): RCBC from the
# demonstration asked for the demonstration's own return, so it drives at the demonstration's
# speed, with a second-difference smoothness term on its actions.
#   roslaunch rcbc train.launch params:=$(rospack find rcbc)/config/torcs_comfort_end.yaml run_name:=rcbc_comfort
# R_hat = r_base + alpha (r_max - r_base) = 129900 at alpha 0 (r_base and r_max as in
# config/torcs_speed_end.yaml, so the two ends compose into one alpha-conditioned policy). The
# estimate is a deterministic episode every 5 iterations: the stochastic training episodes return
# ~112k, and against them lambda only grew and pulled the policy away from the demonstration.
# ppo.action_smoothness 10 on second differences: 30 gave the same Sm, 100 and 300 no longer
# lapped. Measured over seeds 1-3, with what else was tried: docs/reproduction.md, "Smoothing
# the two ends".
trainer:
  ppo: {action_smoothness: 10.0, action_smoothness_order: 2}
  rcbc: {alpha: 0.0, r_base: 129900, r_max: 138000, estimate: deterministic_return, estimate_every: 5}
