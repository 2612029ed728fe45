#pragma once
// The trainer's configuration and the statistics of one iteration. What each option means for
// the learning: the comments here; why the defaults: docs/design.md.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rcbc/envs/env.h"
#include "rcbc/rl/actor_critic.h"
#include "rcbc/rl/lagrange_multiplier.h"

namespace rcbc::rl {

enum class ConstraintEstimate { EpisodeReturn, CriticQ, DiscountedEpisodeReturn, DeterministicReturn };
// "episode_return" | "critic_q" | "discounted_episode_return" | "deterministic_return"
ConstraintEstimate constraintEstimateFromString(const std::string& name);
std::string toString(ConstraintEstimate estimate);

enum class MultiplierKind { Global, Tabular, Network };
MultiplierKind multiplierKindFromString(const std::string& name);  // "global" | "tabular" | "network"
std::string toString(MultiplierKind kind);

enum class ConstraintNormalization { None, Threshold, RMax };
ConstraintNormalization constraintNormalizationFromString(
    const std::string& name);  // "none" | "threshold" | "r_max"
std::string toString(ConstraintNormalization normalization);

// Defaults: SB3's and CleanRL's PPO (docs/design.md, "PPO defaults").
struct PpoConfig {
  double learning_rate = 3e-4;
  int steps_per_iteration = 2048;
  int minibatch_size = 64;
  int epochs = 10;
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double clip_range = 0.2;
  double value_coef = 0.5;
  double entropy_coef = 0.0;
  double max_grad_norm = 0.5;
  bool normalize_advantages = true;  // per minibatch, as SB3
  // Divide learning rewards by the running std of the discounted return and clip to +-10
  // (CleanRL's NormalizeReward / SB3 VecNormalize). Episode returns, metrics and the
  // EpisodeReturn constraint are unaffected; the critic then works in scaled units, so this
  // cannot be combined with the critic-based constraints (CriticQ, model correction).
  bool normalize_rewards = false;
  int max_episode_steps = 0;  // > 0: the trainer truncates longer episodes itself
  // > 0: CAPS's temporal smoothness term (SmoothnessBatch) in every minibatch, over its steps
  // whose next `order` steps are of the same episode and env; 0: off (the paper's losses,
  // bit-identical).
  double action_smoothness = 0.0;
  int action_smoothness_order = 1;  // 1: first differences of the action, 2: second differences
  // > 0: CAPS's spatial term, coef * mean |mu(x) - mu(x + e)|_1 over the minibatch's inputs x
  // with e ~ N(0, spatial_noise^2) on the observation rows (normalised units; alpha untouched).
  double spatial_smoothness = 0.0;
  double spatial_noise = 0.05;
  // Both terms: weight of each action dimension (empty: 1 each), e.g. [1, 0, 0] on TORCS smooths
  // the steering and leaves accel and brake free to brake hard for a hairpin.
  std::vector<double> smoothness_weights;
};

struct RcbcConfig {
  double alpha = 0.8;    // R_hat = r_base + alpha * (r_max - r_base) (or alpha * Q_old when correcting)
  double r_max = 100.0;  // largest achievable undiscounted episode return
  // The return alpha = 0 asks for. 0 is the paper's R_hat = alpha * r_max (bit-identical);
  // the demonstration's own return makes alpha measure the step from its driving to r_max.
  double r_base = 0.0;
  ConstraintEstimate estimate = ConstraintEstimate::EpisodeReturn;
  // DeterministicReturn: deterministic episodes per estimate, and iterations between estimates.
  int estimate_episodes = 1;
  int estimate_every = 1;
  MultiplierKind multiplier = MultiplierKind::Global;
  LagrangeConfig lagrange;  // Global and Tabular
  ConstraintNormalization normalization = ConstraintNormalization::RMax;
  int bc_minibatch_size = 64;  // demonstrated pairs alongside each PPO minibatch
  // > 0 (Box actions): trimmed BC NLL, see BcBatch::trim (robust to corrupted demonstration pairs).
  double bc_trim = 0.0;
  // > 0 (Box actions): a floor on the standard deviation the BC NLL sees, in action units (see
  // BcBatch::min_log_std). Without it, cloning a deterministic expert shrinks the policy's std
  // without bound and the reward term has nothing left to explore with (TORCS: entropy ~ -9).
  double bc_min_std = 0.0;
  // > 0 (Box actions): the temporal smoothness term of ppo.action_smoothness_order (weights
  // ppo.smoothness_weights) also on runs of consecutive demonstrated states, bc_minibatch_size
  // runs per minibatch. The rollout's runs are of the stochastic policy, whose states jump with
  // its exploration noise; the demonstration's are the smooth path the clone drives (0: off).
  double demo_smoothness = 0.0;
  // Discrete actions: each BC sample's action is replaced by a uniformly drawn one with this
  // probability, i.e. an unbiased sample of the cross-entropy to the label-smoothed demonstration
  // (1 - s) * onehot + s / K. The BC term then stops pulling once pi matches that target, so it
  // cannot collapse the policy onto the demonstration and end exploration (Grid-World).
  double bc_label_smoothing = 0.0;
  // Network lambda(s) = softplus(net(normalised s)); trained by Adam on mean_i lambda(s_i) * C_i.
  std::vector<int> multiplier_hidden{32};
  double multiplier_learning_rate = 1e-2;
  int multiplier_epochs = 1;
  // Non-empty: model correction (Eq. 7) from this checkpoint (written by Trainer::save).
  std::string correction_checkpoint;
  // Alpha-conditioned training (beyond the paper): non-empty with policy.alpha_conditioned,
  // each training episode draws its alpha uniformly from this list, the policy input carries
  // it, and each entry has its own lambda (global: multiplier state k <-> alpha_samples[k];
  // tabular: state k * cells + s), updated from the episodes run with that alpha against its
  // own threshold rewardThreshold(alpha_k) (with rcbc.estimate episode_return, deterministic_return: one
  // deterministic estimate per entry every estimate_every iterations, or
  // discounted_episode_return). BC pairs get a random entry's alpha and weight. One network
  // then covers every listed threshold and setAlpha() (deployment, evaluation) switches between
  // them at once. Global or tabular multiplier, no correction.
  std::vector<double> alpha_samples;
  // With alpha_samples: false draws each episode's (and BC pair's) alpha from the list; true draws
  // it uniformly from [min, max] of the list, the list entries being the multiplier bins (each
  // draw updates the nearest entry's lambda, against that entry's own threshold R_hat), so the
  // policy is trained on every alpha of the range, not only on the listed ones.
  bool alpha_uniform = false;
  // With alpha_samples: both smoothness terms (ppo.action_smoothness on the rollout's runs,
  // demo_smoothness on the demonstration's) are weighted 1 + alpha (s - 1) by each run's alpha,
  // from their configured weight at alpha 0 to s times it at alpha 1. With the comfort end's
  // smoothing at alpha 0 and s near the speed end's share of it, the trained middle then trades
  // smoothness for speed the way the two ends do. 1: the same weight at every alpha.
  double smoothness_scale_at_alpha_1 = 1.0;
  // true: weigh them s^alpha instead (the same ends, each alpha step the same ratio), for a
  // smoothness spread over a wide range of weights.
  bool smoothness_scale_geometric = false;
};

struct GailConfig {
  double beta = 1.0;
  std::vector<int> hidden_sizes{64, 64};
  // Calibrated on the unit tests' 1-D task: at 3e-4 and one pass the discriminator stays at
  // chance level for 10 iterations.
  double learning_rate = 1e-3;
  int epochs = 5;  // passes over the rollout per iteration
  int minibatch_size = 64;
};

struct Constrain2Config {
  double epsilon = 1e-10;  // bound on the mean BC NLL (the paper's value)
  LagrangeConfig multiplier;
  int bc_minibatch_size = 64;
};

// R_hat at alpha: r_base + alpha * (r_max - r_base), alpha * r_max when r_base = 0.
inline double rewardThreshold(const RcbcConfig& rcbc, double alpha) {
  return rcbc.r_base + alpha * (rcbc.r_max - rcbc.r_base);
}

struct TrainerConfig {
  // A name in AlgorithmRegistry: "ppo", "ppo_rs", "ppo_gail", "rcbc", "constrain2", or one added.
  std::string algorithm = "ppo";
  std::uint64_t seed = 1;
  ActorCriticConfig policy;
  PpoConfig ppo;
  RcbcConfig rcbc;
  GailConfig gail;
  Constrain2Config constrain2;
  // PpoRs: added to the env reward for learning (never to reported returns).
  std::function<double(const envs::Step&)> reward_shaping;
  // Non-empty: the policy and critic start from this checkpoint's network and normaliser (any
  // algorithm; its own objective and threshold). A checkpoint without an alpha input starts an
  // alpha-conditioned policy with zero weights on alpha: at first it acts the same at every alpha.
  std::string start_checkpoint;
};

// The reward constraint (threshold, constraint) is reported for every algorithm, from
// rcbc.alpha and rcbc.r_max, so baselines can be compared on it; lambda is RCBC's multiplier
// (0 otherwise), mu Constrain2's (0 otherwise).
struct IterationStats {
  int iteration = 0;                      // 1 for the first call
  long long env_steps = 0;                // total so far (estimate_steps included)
  long long estimate_steps = 0;           // this iteration's deterministic-estimate steps
  double estimate_return = 0.0;           // their mean return (NaN when none ran)
  int episodes = 0;                       // finished this iteration
  double mean_episode_return = 0.0;       // env reward, undiscounted; NaN if no episode finished
  double mean_episode_length = 0.0;       // NaN if no episode finished
  std::vector<std::string> metric_names;  // env.metricNames()
  std::vector<double> metric_means;       // mean over this iteration's steps
  int divergences = 0;                    // steps with Step::diverged this iteration
  double alpha = 0.0;
  double threshold = 0.0;   // R_hat (mean over visited pairs when correcting)
  double lambda = 0.0;      // RCBC's multiplier after the update, mean over this iteration's visited pairs
  double mu = 0.0;          // Constrain2's multiplier mu after the update
  double constraint = 0.0;  // C = E_hat[Q] - R_hat (unnormalised); NaN if not estimated
  double bc_loss = 0.0;     // mean BC NLL over the minibatches (NaN if no demonstrations)
  double bc_trimmed = 0.0;  // mean share of BC pairs left out by rcbc.bc_trim
  double policy_loss = 0.0;
  double value_loss = 0.0;
  double entropy = 0.0;
  double approx_kl = 0.0;
  double clip_fraction = 0.0;
  double discriminator_loss = 0.0;  // PpoGail only
  double collect_seconds = 0.0;
  double update_seconds = 0.0;
  double steps_per_second = 0.0;  // this iteration's steps / (collect + update) wall time
};

}  // namespace rcbc::rl
