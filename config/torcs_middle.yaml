# The middle of the TORCS trade-off (trainer_node parameters over config/train_torcs.yaml): a
# correction of the composed alpha blend, trained at alpha 0.2-0.8 with both ends frozen.
# Compose the two ends, then
#   rosrun rcbc rcbc_blend RUNS/rcbc_comfort_best.ckpt RUNS/rcbc_speed_best.ckpt -o RUNS/rcbc_blend.ckpt
#   roslaunch rcbc train.launch params:=$(rospack find rcbc)/config/torcs_middle.yaml \
#       init_checkpoint:=RUNS/rcbc_blend.ckpt init_mode:=start run_name:=rcbc_conditioned
# Why: the plain mix of the two ends' actions left both ends' paths in the middle; the speed head
# steered roughly off its own path, and on one seed of three a lap at alpha 0.8 was slower than at
# 0.6. The correction (policy.alpha_blend_correction) is on the steering only: with the pedals
# corrected too, the speed of neighbouring alphas came out in no order. The thresholds, multiplier
# and estimate are the speed end's (R_hat = 128,500 + alpha 9,500); the smoothness terms are the
# comfort end's, on the steering alone, weighed 1 - 0.7 alpha by each run's alpha
# (rcbc.smoothness_scale_at_alpha_1 0.3: the speed end's 3 is 0.3 of the comfort end's 10), so the
# middle gives up smoothness for speed as the two ends do. With one weight at every alpha, one seed
# of three met R_hat at every alpha in 3 of its 30 evaluations; with this one, 10, 28 and 24 did.
# Measured over seeds 1-3, with what else was tried: docs/reproduction.md, "Training the middle".
iterations: 300
alpha_max: 1.0
# The evaluation that picks the checkpoint covers the two ends too: among the checkpoints that
# meet R_hat at every alpha, the latest whose first-lap steering Sm does not fall by more than
# 10 % from one alpha to the next drives (include/rcbc/rl/checkpoint_selection.h).
eval_alphas: [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
trainer:
  policy: {alpha_conditioned: true, alpha_blend: true, alpha_blend_correction: [1.0, 0.0, 0.0]}
  ppo: {action_smoothness: 10.0, action_smoothness_order: 2, smoothness_weights: [1.0, 0.0, 0.0]}
  rcbc: {alpha: 1.0, r_base: 128500, r_max: 138000, estimate: deterministic_return, estimate_every: 5,
         lagrange: {initial: 20.0, learning_rate: 5}, demo_smoothness: 30.0,
         alpha_samples: [0.2, 0.4, 0.6, 0.8], smoothness_scale_at_alpha_1: 0.3}
