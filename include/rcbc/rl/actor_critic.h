#pragma once
// The policy and critic of every algorithm here: an actor MLP (Gaussian mean with a
// state-independent log-std for Box actions, categorical logits for Discrete ones) and a
// value MLP, both over ONE flat parameter vector [actor | log_std (Box only) | critic], fed by
// a running observation normaliser. Optionally alpha-conditioned: alpha is appended to the
// normalised observation, so one network can cover several reward thresholds and set_alpha
// changes the behaviour at the next step.
//
// Box actions: the sampled action is stored unclipped (its log-prob is what PPO needs); the
// env receives it clipped to [low, high] (as SB3 does). The deterministic action is the mean,
// clipped. Discrete actions: the env receives the index as a double.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "rcbc/common/random.h"
#include "rcbc/envs/env.h"
#include "rcbc/nn/checkpoint.h"
#include "rcbc/nn/distributions.h"
#include "rcbc/nn/mlp.h"
#include "rcbc/nn/running_normalizer.h"
#include "rcbc/rl/actor_network.h"

namespace rcbc::rl {

struct ActorCriticConfig {
  std::vector<int> hidden_sizes{64, 64};
  nn::Activation activation = nn::Activation::Tanh;
  double initial_log_std = 0.0;
  bool normalize_observations = true;
  double observation_clip = 10.0;
  bool alpha_conditioned = false;  // append alpha to the network input
  // With alpha_conditioned: the actor is two heads over the observation mixed by alpha
  // (ActorNetwork); the critic still takes alpha as an input.
  bool alpha_blend = false;
  // With alpha_blend, non-empty: a correction of the mix with this scale per action output
  // (ActorNetwork), trained at the middle alphas. Such a network trains its correction, log-std
  // and critic only: the two heads and the observation normaliser stay as composed, so alpha 0
  // and 1 drive exactly as the ends.
  std::vector<double> alpha_blend_correction;
};

// One PPO minibatch, gathered into contiguous columns (the trainer reuses the buffers).
template <typename Scalar>
struct PpoBatch {
  nn::Matrix<Scalar> inputs;   // input x B
  nn::Matrix<Scalar> actions;  // action x B (raw samples / indices)
  nn::RowVector<Scalar> old_log_probs;
  nn::RowVector<Scalar> advantages;     // already normalised if wanted
  nn::RowVector<Scalar> returns;        // critic targets
  nn::RowVector<Scalar> actor_weights;  // per-sample weight of the surrogate term; empty = 1
  int size() const { return static_cast<int>(inputs.cols()); }
};

// One behaviour-cloning minibatch of demonstrated pairs.
template <typename Scalar>
struct BcBatch {
  nn::Matrix<Scalar> inputs;      // input x B (normalised with the current statistics)
  nn::Matrix<Scalar> actions;     // demonstrated env actions (indices for Discrete)
  nn::RowVector<Scalar> weights;  // per-sample weight of the NLL term; empty = 1
  // > 0 (Box actions): a trimmed NLL. A pair whose action lies more than `trim` policy standard
  // deviations from the policy mean in any dimension gets weight 0, so a few corrupted pairs
  // (the noisy demonstration's negated actions) cannot widen the Gaussian; 0: plain NLL.
  double trim = 0.0;
  // Box actions: the NLL uses max(log_std, min_log_std) and passes no gradient to a log-std at
  // or below the floor: the demonstrator is modelled as acting with at least this noise, so
  // cloning a deterministic expert cannot shrink the Gaussian towards 0 (NLL -> -inf) and end
  // the exploration the reward term needs. -inf: plain NLL.
  double min_log_std = -std::numeric_limits<double>::infinity();
  int size() const { return static_cast<int>(inputs.cols()); }
};

// A temporal smoothness term after CAPS (Mysore et al. 2021) on runs of consecutive steps of one
// episode: coef * mean_j sum_i |D_i| over the actor's outputs (Gaussian means, or logits), where
// D is the first difference out(s_t) - out(s_t+1) (order 1) or the second one
// out(s_t) - 2 out(s_t+1) + out(s_t+2) (order 2). Per dimension and not squared (CAPS takes
// the L2 norm of the first difference): every dimension gets the same pull however small its
// change, so steering jitter of 0.001 is held down even while the throttle changes by 0.5. The
// second difference leaves a steady ramp of the steering (a smooth turn-in) alone and penalises
// only its wiggles, which is what CAPS Sm measures. Optional weights per dimension.
template <typename Scalar>
struct SmoothnessBatch {
  nn::Matrix<Scalar> steps[3];  // input x P each: s_t, s_t+1 (and s_t+2 for order 2)
  int order = 1;                // 1 or 2
  double coef = 0.0;
  // Weight of each output dimension's |D_i| (e.g. 1, 0, 0: TORCS's steering only); empty: 1 each.
  nn::Vector<Scalar> weights;
  // Weight of each run (e.g. by the alpha of its input, rcbc.smoothness_scale_at_alpha_1); empty: 1 each.
  nn::Vector<Scalar> run_weights;
  int size() const { return static_cast<int>(steps[0].cols()); }
};

struct LossCoefficients {
  double clip_range = 0.2;
  double value_coef = 0.5;
  double entropy_coef = 0.0;
};

// Unweighted means, for logging (the gradient uses the weights).
struct LossReport {
  double total = 0.0;        // the loss whose gradient was returned
  double policy_loss = 0.0;  // mean clipped surrogate loss -min(r A, clip(r) A)
  double value_loss = 0.0;   // mean (V - return)^2
  double entropy = 0.0;
  double bc_nll = 0.0;      // mean -log pi(a_demo | s_demo) (over all pairs, trimmed or not)
  double bc_trimmed = 0.0;  // share of BC pairs the trim left out
  double approx_kl = 0.0;   // mean (r - 1) - log r
  double clip_fraction = 0.0;
  double action_change = 0.0;  // mean weighted |D|_1 of the smoothness batch (SmoothnessBatch)
};

template <typename Scalar>
class ActorCritic {
 public:
  using Mat = nn::Matrix<Scalar>;
  using Vec = nn::Vector<Scalar>;
  using Row = nn::RowVector<Scalar>;

  ActorCritic() = default;
  // Throws std::invalid_argument for an empty/Discrete observation space or an empty action space.
  ActorCritic(const envs::Space& observation_space, const envs::Space& action_space,
              const ActorCriticConfig& config, Rng& rng);

  const envs::Space& observationSpace() const { return observation_space_; }
  const envs::Space& actionSpace() const { return action_space_; }
  const ActorCriticConfig& config() const { return config_; }
  bool discrete() const { return action_space_.kind == envs::Space::Kind::Discrete; }
  int observationSize() const { return observation_space_.size; }
  int inputSize() const { return observation_space_.size + (config_.alpha_conditioned ? 1 : 0); }
  // Rows of a stored action: action dimension (Box) or 1 (Discrete index).
  int actionSize() const { return action_space_.vectorSize(); }

  int numParameters() const { return static_cast<int>(parameters_.size()); }
  Vec& parameters() { return parameters_; }
  const Vec& parameters() const { return parameters_; }
  const ActorNetwork<Scalar>& actor() const { return actor_; }
  const nn::Mlp<Scalar>& critic() const { return critic_; }
  int logStdOffset() const { return actor_.numParameters(); }
  // Parameters [0, frozenParameters()) take no training step, and the normaliser no update
  // (the corrected blend's two heads); 0 for every other network.
  int frozenParameters() const { return actor_.corrected() ? actor_.correctionOffset() : 0; }
  bool frozenNormalizer() const { return actor_.corrected(); }
  int criticOffset() const { return critic_offset_; }
  Eigen::Map<const Vec> logStd() const;  // empty for Discrete

  nn::RunningNormalizer& normalizer() { return normalizer_; }
  const nn::RunningNormalizer& normalizer() const { return normalizer_; }

  // Alpha fed to an alpha-conditioned network (ignored otherwise).
  double alpha() const { return alpha_; }
  void setAlpha(double alpha) { alpha_ = alpha; }

  // Network inputs from raw observations (observationSize() x B): normalised (+ alpha row).
  void makeInputs(const Eigen::Ref<const Eigen::MatrixXd>& observations, Mat& inputs) const;
  void makeInputs(const Eigen::Ref<const Eigen::MatrixXd>& observations, double alpha, Mat& inputs) const;

  // One step from one input column: env action (clipped Box action or index), raw action as
  // stored for PPO, its log-prob and V(s). deterministic: the mode (mean / argmax).
  void act(const Eigen::Ref<const Mat>& input, Rng& rng, bool deterministic, Eigen::VectorXd& env_action,
           Eigen::Ref<Vec> raw_action, double& log_prob, double& value) const;
  // Deployment: raw observation -> deterministic env action (uses the current alpha).
  Eigen::VectorXd actDeterministic(const Eigen::VectorXd& observation) const;
  // Values of a batch of inputs.
  void values(const Eigen::Ref<const Mat>& inputs, Row& out) const;
  double value(const Eigen::Ref<const Mat>& input) const;  // one column
  // Log-probs of given actions (raw/indices) for a batch of inputs.
  void logProbs(const Eigen::Ref<const Mat>& inputs, const Eigen::Ref<const Mat>& actions, Row& out) const;

  // Loss on one minibatch and its gradient (grad is overwritten, numParameters() values):
  //   total = mean_i w_i * -min(r_i A_i, clip(r_i, 1 +- eps) A_i)      (ppo, w = actor_weights)
  //         + value_coef * mean_i (V_i - R_i)^2                           (ppo)
  //         - entropy_coef * mean entropy                                 (ppo)
  //         + mean_j v_j * -log pi(a_j | s_j)                             (bc, v = weights)
  //         + coef * mean_k |difference of out along s_k, s_k+1(, s_k+2)|_1 (smoothness)
  // Any batch may be null (pure PPO, pure BC); with ppo == null no critic term is formed.
  LossReport lossAndGradient(const PpoBatch<Scalar>* ppo, const BcBatch<Scalar>* bc,
                             const LossCoefficients& coefficients, Vec& grad,
                             const SmoothnessBatch<Scalar>* smoothness = nullptr) const;
  // The smoothness term alone, ADDED to grad (a second batch in the same update, e.g. CAPS's
  // spatial pairs); returns its loss.
  double addSmoothnessGradient(const SmoothnessBatch<Scalar>& batch, Vec& grad) const;

  // Tensors "<prefix>parameters", normaliser "<prefix>normalizer/..."; metadata: observation
  // and action spec, hidden sizes, activation, alpha-conditioned flag.
  void save(nn::Checkpoint& checkpoint, const std::string& prefix = "policy/") const;
  // Rebuilds the network from the checkpoint's metadata; std::runtime_error naming the file
  // on any mismatch.
  static ActorCritic load(const nn::Checkpoint& checkpoint, const std::string& prefix = "policy/");
  // Convenience for deployment (policy_node): load(Checkpoint::load(path)). alpha() is then the
  // alpha the policy was saved with (the trained threshold of a fixed-alpha policy).
  static ActorCritic loadFile(const std::string& path) { return load(nn::Checkpoint::load(path)); }

  // Takes `source`'s weights, log-std and observation normaliser (starting a run from another's
  // network). Same spaces, hidden sizes and activation, else std::invalid_argument naming what
  // differs. A source without the alpha input may start an alpha-conditioned network: the alpha
  // column gets zero weights, so the copy acts exactly as the source at every alpha.
  // An alpha-blended network takes a single-head source's actor into both heads; a corrected
  // blend takes a plain blend's two heads and keeps its own (new: zero) correction.
  void copyNetworkFrom(const ActorCritic& source);
  // Alpha-blended networks: head `head` (0: alpha = 0, 1: alpha = 1) takes `source`'s actor (a
  // single head without the alpha input). The source's observation normaliser is folded into
  // the head's first layer, so under this network's normaliser the head computes what the
  // source does (exactly, for observations within both normalisers' clip range). The log-std,
  // critic and normaliser stay. std::invalid_argument naming what does not fit.
  void copyHeadFrom(const ActorCritic& source, int head);

  // Same network with the other Scalar (e.g. float -> double for gradient checks).
  template <typename Other>
  ActorCritic<Other> cast() const;

 private:
  // The terms of lossAndGradient(), each adding its loss to `total` and its gradient to `grad`.
  void addPolicyTerms(const PpoBatch<Scalar>& batch, const LossCoefficients& coefficients, Vec& grad,
                      LossReport& report, double& total) const;
  void addValueTerm(const PpoBatch<Scalar>& batch, const LossCoefficients& coefficients, Vec& grad,
                    LossReport& report, double& total) const;
  void addBcTerm(const BcBatch<Scalar>& batch, Vec& grad, LossReport& report, double& total) const;
  void addSmoothnessTerm(const SmoothnessBatch<Scalar>& batch, Vec& grad, LossReport& report,
                         double& total) const;
  // Actor outputs for `inputs` (into cache) and log pi(actions) under log_std; returns the outputs.
  const Mat& actorLogProbs(const Eigen::Ref<const Mat>& inputs, const Eigen::Ref<const Mat>& actions,
                           const Eigen::Ref<const Vec>& log_std, ActorCache<Scalar>& cache,
                           Row& log_probs) const;
  template <typename>
  friend class ActorCritic;
  envs::Space observation_space_;
  envs::Space action_space_;
  ActorCriticConfig config_;
  ActorNetwork<Scalar> actor_;
  nn::Mlp<Scalar> critic_;
  int critic_offset_ = 0;
  Vec parameters_;
  nn::RunningNormalizer normalizer_;
  double alpha_ = 1.0;
  // Scratch for the single-step and batch paths (mutable: const methods reuse the buffers).
  mutable ActorCache<Scalar> actor_cache_, bc_cache_, smooth_caches_[3];
  mutable nn::MlpCache<Scalar> critic_cache_;
  mutable Mat scratch_input_, d_out_, d_bc_out_, d_value_, d_smooth_;
  mutable Vec raw_scratch_;
  mutable Row row_a_, row_b_, row_c_, row_d_;
};

template <typename Scalar>
template <typename Other>
ActorCritic<Other> ActorCritic<Scalar>::cast() const {
  ActorCritic<Other> out;
  out.observation_space_ = observation_space_;
  out.action_space_ = action_space_;
  out.config_ = config_;
  out.actor_ = ActorNetwork<Other>(actor_.sizes(), actor_.head().hiddenActivation(), actor_.blended(),
                                   actor_.correctionScale());
  out.critic_ = nn::Mlp<Other>(critic_.sizes(), critic_.hiddenActivation(), critic_.outputActivation());
  out.critic_offset_ = critic_offset_;
  out.parameters_ = parameters_.template cast<Other>();
  out.normalizer_ = normalizer_;
  out.alpha_ = alpha_;
  return out;
}

extern template class ActorCritic<float>;
extern template class ActorCritic<double>;

using Policy = ActorCritic<float>;

}  // namespace rcbc::rl
