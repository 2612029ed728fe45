#pragma once
// One trainer for PPO and everything built on it: PPO+RS, PPO+GAIL, RCBC (paper Eq. 6/7) and
// Constrain2 (Eq. 8). iterate() collects steps_per_iteration env steps with the current
// policy, then runs `epochs` passes of minibatch updates, and returns the iteration's stats.
// Seeded: the same config (seed included) and env(s) give a bit-identical run. With N envs the
// collection runs in N threads, one per env (its own random streams derived from the seed, its own
// slice of the rollout buffer; the updates stay single-threaded): deterministic for a fixed seed
// and N, and N = 1 is the single-env trainer exactly.
//
// RCBC choices (the paper leaves these open; see also DESIGN.md):
//  - Loss per minibatch: lambda/(lambda+1) * PPO clipped surrogate on the env reward
//    + 1/(lambda+1) * BC NLL of a demonstration minibatch of bc_minibatch_size pairs drawn
//    alongside each PPO minibatch (sampled uniformly with the trainer's RNG); the critic and
//    entropy terms are unweighted. With a state-dependent lambda the weights are per pair:
//    lambda(s_t) on visited pairs, lambda(s_demo) on demonstrated pairs.
//  - Threshold R_hat = alpha * r_max.
//  - Constraint value C = E_hat[Q] - R_hat, where E_hat[Q] is, by default (EpisodeReturn), the
//    mean undiscounted return of the episodes finished in the iteration (= E[Q(s0, a0)] with
//    gamma = 1, the quantity r_max is expressed in). CriticQ uses the mean over visited pairs of
//    lambda-return Q_hat(s,a) = A_GAE + V(s), the critic's TD(lambda) estimate of Q(s,a) (discounted
//    units: give r_max in the same units). DiscountedEpisodeReturn is EpisodeReturn with the
//    discounted return sum_t gamma^t r_t of the episode from its reset (gamma = ppo.gamma), i.e.
//    E[Q(s0, a0)] in the agent's own discounted objective: path length then counts, which the
//    Grid-World needs (see config/gridworld/two_doors.txt). DeterministicReturn (RCBC, global
//    multiplier, no correction or alpha sampling) runs rcbc.estimate_episodes extra episodes with
//    the deterministic (mean) action of the policy that collected the iteration, after the
//    collection, on the (first) training env, and uses their mean undiscounted return: the return
//    of the policy that is deployed and evaluated, which stochastic training episodes understate
//    once the BC term widens the Gaussian (noisy demonstrations). Those steps are counted in
//    env_steps (and estimate_steps); the training episode in progress is abandoned (the next
//    iteration starts a new one). With rcbc.estimate_every = k > 1 the rollouts run every k-th
//    iteration only and lambda is unchanged in between. Other algorithms report the
//    EpisodeReturn constraint instead (no extra steps).
//  - Per-state constraint (Tabular / Network lambda): each visited pair of an episode finished
//    in the iteration gets C(s,a) = G(episode) - R_hat, G the undiscounted return of its whole
//    episode (past + future; discounted from the reset for DiscountedEpisodeReturn). This is "does passing
//    through s lead to an episode meeting the bound", in the units of R_hat, without a discount mismatch.
//    CriticQ uses Q_hat(s,a) per pair. Tabular: C(s) is the mean over the iteration's pairs in s; states not
//    visited keep lambda.
//  - C is divided by a scale before the multiplier update (RMax: r_max; Threshold: |R_hat|;
//    None: 1) so the multiplier learning rate is independent of the reward scale.
//  - Model correction (Eq. 7, correction_checkpoint set): policy and critic start from the
//    checkpoint, a frozen copy of the old critic gives Q_old(s,a) = r + gamma * V_old(s')
//    (0 bootstrap on termination), R_hat(s,a) = alpha * Q_old(s,a) and the per-pair constraint
//    is C(s,a) = Q_hat(s,a) - alpha * Q_old(s,a) with Q_hat = A_GAE + V(s) of the current
//    critic (same discounted units as Q_old). The global C is the mean over visited pairs.
//    With estimate DiscountedEpisodeReturn, Eq. 7 is taken at the episode's first pair instead:
//    each pair of an episode gets C = G_gamma(episode) - alpha * V_old(s0) (the old policy's
//    discounted return from the same start), as plain RCBC with R_hat = alpha * V_old(s0).
//  - The multiplier is updated once per iteration, from the iteration's rollout, BEFORE the
//    policy update (so the update already uses the new weights). Without an estimate (no
//    episode finished, EpisodeReturn) lambda is unchanged.
// Constrain2 (Eq. 8): maximise the PPO objective subject to BC NLL <= epsilon. A multiplier
// mu >= 0 (same LagrangeMultiplier, constraint epsilon - NLL, NLL the mean over the whole
// demonstration set before the update) rises while NLL > epsilon; the loss uses the same
// bounded re-weighting as RCBC:
// 1/(mu+1) * PPO + mu/(mu+1) * NLL.
// PPO+GAIL: a discriminator D(s,a) (MLP, logistic loss, demo = 1, policy = 0) trained each
// iteration; learning reward = env reward + beta * -log(1 - D(s,a)).
// PPO+RS: learning reward = env reward + reward_shaping(step).
// Episode returns, metrics and constraints always use the env reward alone.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rcbc/common/random.h"
#include "rcbc/data/demonstration_dataset.h"
#include "rcbc/envs/env.h"
#include "rcbc/rl/actor_critic.h"
#include "rcbc/rl/lagrange_multiplier.h"

namespace rcbc::rl {

enum class Algorithm { Ppo, PpoRs, PpoGail, Rcbc, Constrain2 };
// "ppo" | "ppo_rs" | "ppo_gail" | "rcbc" | "constrain2" (std::invalid_argument otherwise).
Algorithm algorithmFromString(const std::string& name);
std::string toString(Algorithm algorithm);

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

// Defaults: SB3/CleanRL PPO (REFERENCE.md).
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
};

struct RcbcConfig {
  double alpha = 0.8;    // R_hat = alpha * r_max (or alpha * Q_old when correcting)
  double r_max = 100.0;  // largest achievable undiscounted episode return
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
  // own threshold alpha_k * r_max (with rcbc.estimate episode_return or
  // discounted_episode_return). BC pairs get a random entry's alpha and weight. One network
  // then covers every listed threshold and setAlpha() (deployment, evaluation) switches between
  // them at once. Global or tabular multiplier, no correction.
  std::vector<double> alpha_samples;
  // With alpha_samples: false draws each episode's (and BC pair's) alpha from the list; true draws
  // it uniformly from [min, max] of the list, the list entries being the multiplier bins (each
  // draw updates the nearest entry's lambda, against its own threshold alpha * r_max), so the
  // policy is trained on every alpha of the range, not only on the listed ones.
  bool alpha_uniform = false;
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

struct TrainerConfig {
  Algorithm algorithm = Algorithm::Ppo;
  std::uint64_t seed = 1;
  ActorCriticConfig policy;
  PpoConfig ppo;
  RcbcConfig rcbc;
  GailConfig gail;
  Constrain2Config constrain2;
  // PpoRs: added to the env reward for learning (never to reported returns).
  std::function<double(const envs::Step&)> reward_shaping;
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

struct EvaluationResult {
  std::vector<double> returns;  // env reward, undiscounted
  std::vector<int> lengths;
  std::vector<std::string> metric_names;
  std::vector<std::vector<double>> metric_means;  // [episode][metric], mean over steps
  std::vector<std::vector<int>> paths;  // [episode] discrete_state after reset, then after each step
  int divergences = 0;
  double meanReturn() const;
};

// Runs `episodes` episodes with the deterministic (mode) action; env resets are seeded by seed.
// max_steps > 0 truncates longer episodes.
EvaluationResult evaluatePolicy(const Policy& policy, envs::Env& env, int episodes, std::uint64_t seed,
                                int max_steps = 0);

class Trainer {
 public:
  // demonstrations: required for Rcbc, Constrain2 and PpoGail (std::invalid_argument otherwise,
  // also when its sizes do not match the env); must outlive the trainer. The env must outlive it too.
  Trainer(envs::Env& env, const TrainerConfig& config,
          const data::DemonstrationDataset* demonstrations = nullptr);
  // Parallel collection from envs.size() envs (same name and spaces, distinct objects, each
  // outliving the trainer), one thread each; each iteration's steps_per_iteration steps are split
  // into contiguous slices (the first T % N envs collect one more). Collector i > 0 acts with a copy
  // of the policy taken at the start of the iteration and its own observation-normaliser copy,
  // whose observations are merged into the trainer's after the collection. Env 0 is the "training
  // env" (deterministic estimate, checkpoint metadata).
  Trainer(const std::vector<envs::Env*>& envs, const TrainerConfig& config,
          const data::DemonstrationDataset* demonstrations = nullptr);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  IterationStats iterate();

  // Deterministic evaluation with the current policy. If env is the training env, the
  // in-progress training episode is abandoned (the next iterate() starts a new one).
  EvaluationResult evaluate(envs::Env& env, int episodes, std::uint64_t seed, int max_steps = 0);

  // Effective from the next update (trainer_node's set_alpha calls this between iterations).
  void setAlpha(double alpha);
  double alpha() const;
  double threshold() const;  // alpha * r_max

  const TrainerConfig& config() const { return config_; }
  Policy& policy() { return policy_; }
  const Policy& policy() const { return policy_; }
  // Global or tabular multiplier (RCBC; alpha-conditioned training: one entry, or one table, per
  // alpha_samples value), or mu (Constrain2).
  const LagrangeMultiplier& multiplier() const { return multiplier_; }
  // lambda(s) for any kind: global value, table entry of discrete_state, or the network at obs
  // (alpha-conditioned training: the entry of the alpha_samples value nearest to alpha()).
  double lambdaAt(const Eigen::VectorXd& observation, int discrete_state) const;
  // Alpha-conditioned training: each alpha_samples entry's lambda, in list order (tabular: the
  // mean over that entry's table). Empty for a fixed-alpha run or a lambda network.
  std::vector<double> lambdaPerAlpha() const;
  int iteration() const { return iteration_; }
  int numEnvs() const;
  long long envSteps() const { return env_steps_; }

  // Whole learner state: policy + critic + normaliser, multiplier(s), Adam state, counters;
  // metadata: algorithm, env name, spaces, alpha, r_max, alpha_conditioned, seed, plus extra.
  void save(const std::string& path, const std::map<std::string, std::string>& extra_metadata = {}) const;
  // Restores a save() of a trainer with the same env spaces and network sizes
  // (std::runtime_error naming the file otherwise).
  void load(const std::string& path);

 private:
  struct Impl;
  envs::Env& env_;
  TrainerConfig config_;
  const data::DemonstrationDataset* demonstrations_;
  Policy policy_;
  LagrangeMultiplier multiplier_;
  int iteration_ = 0;
  long long env_steps_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rcbc::rl
