#include "rcbc/rl/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "rcbc/nn/adam.h"
#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/rollout_buffer.h"

namespace rcbc::rl {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double softplus(double z) { return z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z)); }
double sigmoid(double z) {
  if (z >= 0) return 1.0 / (1.0 + std::exp(-z));
  const double e = std::exp(z);
  return e / (1.0 + e);
}

// Uniform index in [0, n) from the engine (portable, unlike std::uniform_int_distribution).
int uniformIndex(Rng& rng, int n) { return static_cast<int>(rng() % static_cast<std::uint64_t>(n)); }

// What a constraint value C is divided by (rcbc.normalization): |R_max|, |threshold| or 1; a
// scale of ~0 counts as 1.
double constraintScale(const RcbcConfig& rc, double threshold) {
  double scale = 1.0;
  if (rc.normalization == ConstraintNormalization::RMax) scale = std::abs(rc.r_max);
  if (rc.normalization == ConstraintNormalization::Threshold) scale = std::abs(threshold);
  return scale > 1e-12 ? scale : 1.0;
}

void shuffle(std::vector<int>& v, Rng& rng) {
  for (int i = static_cast<int>(v.size()) - 1; i > 0; --i) std::swap(v[i], v[uniformIndex(rng, i + 1)]);
}

std::string observationKey(const Eigen::VectorXd& obs) {
  return std::string(reinterpret_cast<const char*>(obs.data()), obs.size() * sizeof(double));
}

bool sameSpace(const envs::Space& a, const envs::Space& b) {
  if (a.kind != b.kind || a.size != b.size) return false;
  if (a.kind == envs::Space::Kind::Box) {
    return a.low.size() == b.low.size() && (a.low.array() == b.low.array()).all() &&
           (a.high.array() == b.high.array()).all();
  }
  return true;
}

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

template <typename E>
E parseEnum(const std::string& name, std::initializer_list<std::pair<const char*, E>> choices,
            const char* what) {
  std::string list;
  for (const auto& [n, e] : choices) {
    if (name == n) return e;
    list += (list.empty() ? "" : ", ") + std::string(n);
  }
  throw std::invalid_argument(std::string("unknown ") + what + " '" + name + "' (choose " + list + ")");
}

}  // namespace

Algorithm algorithmFromString(const std::string& name) {
  return parseEnum<Algorithm>(name,
                              {{"ppo", Algorithm::Ppo},
                               {"ppo_rs", Algorithm::PpoRs},
                               {"ppo_gail", Algorithm::PpoGail},
                               {"rcbc", Algorithm::Rcbc},
                               {"constrain2", Algorithm::Constrain2}},
                              "algorithm");
}
std::string toString(Algorithm a) {
  switch (a) {
    case Algorithm::Ppo:
      return "ppo";
    case Algorithm::PpoRs:
      return "ppo_rs";
    case Algorithm::PpoGail:
      return "ppo_gail";
    case Algorithm::Rcbc:
      return "rcbc";
    case Algorithm::Constrain2:
      return "constrain2";
  }
  return "ppo";
}
ConstraintEstimate constraintEstimateFromString(const std::string& name) {
  return parseEnum<ConstraintEstimate>(
      name,
      {{"episode_return", ConstraintEstimate::EpisodeReturn},
       {"critic_q", ConstraintEstimate::CriticQ},
       {"discounted_episode_return", ConstraintEstimate::DiscountedEpisodeReturn},
       {"deterministic_return", ConstraintEstimate::DeterministicReturn}},
      "constraint estimate");
}
std::string toString(ConstraintEstimate e) {
  if (e == ConstraintEstimate::DiscountedEpisodeReturn) return "discounted_episode_return";
  if (e == ConstraintEstimate::DeterministicReturn) return "deterministic_return";
  return e == ConstraintEstimate::CriticQ ? "critic_q" : "episode_return";
}
MultiplierKind multiplierKindFromString(const std::string& name) {
  return parseEnum<MultiplierKind>(name,
                                   {{"global", MultiplierKind::Global},
                                    {"tabular", MultiplierKind::Tabular},
                                    {"network", MultiplierKind::Network}},
                                   "multiplier kind");
}
std::string toString(MultiplierKind k) {
  return k == MultiplierKind::Tabular ? "tabular" : (k == MultiplierKind::Network ? "network" : "global");
}
ConstraintNormalization constraintNormalizationFromString(const std::string& name) {
  return parseEnum<ConstraintNormalization>(name,
                                            {{"none", ConstraintNormalization::None},
                                             {"threshold", ConstraintNormalization::Threshold},
                                             {"r_max", ConstraintNormalization::RMax}},
                                            "constraint normalization");
}
std::string toString(ConstraintNormalization n) {
  return n == ConstraintNormalization::None
             ? "none"
             : (n == ConstraintNormalization::Threshold ? "threshold" : "r_max");
}

double EvaluationResult::meanReturn() const {
  if (returns.empty()) return kNaN;
  double s = 0;
  for (double r : returns) s += r;
  return s / static_cast<double>(returns.size());
}

EvaluationResult evaluatePolicy(const Policy& policy, envs::Env& env, int episodes, std::uint64_t seed,
                                int max_steps) {
  EvaluationResult result;
  result.metric_names = env.metricNames();
  const std::size_t n_metrics = result.metric_names.size();
  envs::Step step;
  Eigen::MatrixXf input;
  Eigen::VectorXf raw(policy.actionSize());
  Eigen::VectorXd action;
  for (int e = 0; e < episodes; ++e) {
    Rng rng(deriveSeed(seed, static_cast<std::uint64_t>(e)));
    env.reset(rng, step);
    std::vector<int> path{step.discrete_state};
    std::vector<double> metric_sum(n_metrics, 0.0);
    double ret = 0.0;
    int length = 0;
    while (true) {
      policy.makeInputs(step.observation, input);
      double lp = 0, v = 0;
      policy.act(input, rng, true, action, raw, lp, v);
      env.step(action, step);
      ret += step.reward;
      ++length;
      path.push_back(step.discrete_state);
      for (std::size_t k = 0; k < n_metrics && k < step.metrics.size(); ++k) metric_sum[k] += step.metrics[k];
      if (step.diverged) ++result.divergences;
      if (step.done() || (max_steps > 0 && length >= max_steps)) break;
    }
    for (double& m : metric_sum) m /= length;
    result.returns.push_back(ret);
    result.lengths.push_back(length);
    result.metric_means.push_back(std::move(metric_sum));
    result.paths.push_back(std::move(path));
  }
  return result;
}

// One experience collector per training env. Collector 0 drives the first env with the
// trainer's own random streams and acts with the trainer's policy, exactly as a single-env
// trainer does; collector i >= 1 has its own streams (derived from the seed and i) and acts with
// a copy of the policy taken at the start of each iteration (the policy's caches are not
// shareable between threads). Each writes its own slice of the rollout buffer.
struct Collector {
  int index = 0;
  envs::Env* env = nullptr;
  Rng env_rng, policy_rng, alpha_rng;
  envs::Step step;
  bool need_reset = true;
  long long episodes_started = 0;
  long long episode_id = 0;    // episodes_started * collectors + index: unique across collectors
  double episode_alpha = 0.0;  // alpha-conditioned training: the running episode's alpha
  double episode_return = 0.0;
  double episode_discounted_return = 0.0;  // sum_t gamma^t r_t since the reset
  double episode_discount = 1.0;           // gamma^t of the next reward
  double episode_old_value = 0.0;          // correction: V_old(s0) of the running episode
  int episode_length = 0;
  double running_return = 0.0;  // reward normalisation: this env's running discounted return
  Eigen::MatrixXf step_input, old_input;
  Eigen::VectorXf raw_action;
  Eigen::VectorXd env_action;
  std::unique_ptr<Policy> policy, old_policy;  // collectors >= 1: own copies
  // Collectors >= 1: the observations their copy's normaliser saw, merged into the trainer's
  // normaliser (in collector order) after the collection; and their discrete states (Tabular).
  Eigen::MatrixXd observations;
  int observed = 0;
  std::vector<std::pair<std::string, int>> observation_states;
  // This iteration: the buffer slice [begin, end) and what finished in it.
  int begin = 0, end = 0;
  std::vector<double> finished_returns, finished_discounted, finished_old_value;
  std::vector<int> finished_lengths;
  std::vector<double> finished_alpha;
  std::vector<long long> finished_ids;
  std::vector<double> metric_sums;
  int divergences = 0;
  std::exception_ptr error;
};

struct Trainer::Impl {
  Rng batch_rng;
  double alpha = 0.8;
  // Alpha-conditioned training: the alpha list (the multiplier bins) and the alpha of every
  // stored step.
  std::vector<double> alpha_samples;
  bool alpha_uniform = false;
  std::vector<double> pair_alpha;
  int lambda_cells = 1;  // alpha-conditioned: multiplier entries per alpha (cells if tabular, else 1)
  bool samplingAlpha() const { return !alpha_samples.empty(); }
  // The multiplier entry of alpha entry k in discrete state s (s < 0 or global: the alpha's first).
  int alphaLambdaIndex(int k, int s) const { return k * lambda_cells + (lambda_cells > 1 && s >= 0 ? s : 0); }
  // The multiplier value of bin k in discrete state s; a cell never visited (tabular, s < 0)
  // carries no constraint information: the initial lambda.
  double binLambda(const LagrangeMultiplier& multiplier, int k, int s) const {
    return lambda_cells > 1 && s < 0 ? multiplier.config().initial : multiplier.value(alphaLambdaIndex(k, s));
  }
  double inputAlpha(const Collector& c) const { return samplingAlpha() ? c.episode_alpha : alpha; }
  // One draw: an entry of the list, or (alpha_uniform) an alpha uniform in [min, max] of the list.
  double drawAlpha(Rng& rng) const {
    if (!alpha_uniform) return alpha_samples[uniformIndex(rng, static_cast<int>(alpha_samples.size()))];
    const auto [lo, hi] = std::minmax_element(alpha_samples.begin(), alpha_samples.end());
    return *lo + (*hi - *lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
  }
  // The multiplier bin of an alpha: the nearest list entry.
  int nearestAlpha(double a) const {
    int best = 0;
    for (int k = 1; k < static_cast<int>(alpha_samples.size()); ++k) {
      if (std::abs(alpha_samples[k] - a) < std::abs(alpha_samples[best] - a)) best = k;
    }
    return best;
  }
  std::vector<Collector> collectors;
  RolloutBuffer buffer;
  nn::Adam<float> adam;
  Eigen::VectorXf grad;
  PpoBatch<float> mb;
  BcBatch<float> bc;
  std::vector<int> perm;
  // Reward normalisation: statistics of the running discounted returns.
  nn::RunningNormalizer return_stats{1};

  // Demonstrations.
  Eigen::MatrixXf demo_actions;  // action x D (float)
  Eigen::MatrixXf demo_inputs;   // refreshed every iteration (normaliser moves)
  std::vector<int> demo_states;  // discrete states of demo pairs (Tabular), -1 unknown
  Eigen::VectorXf demo_lambda;   // lambda(s_demo) this iteration
  std::unordered_map<std::string, int> observation_states;  // Tabular: observation -> discrete state

  // Model correction.
  std::unique_ptr<Policy> old_policy;
  Eigen::MatrixXf old_input;
  Eigen::RowVectorXf q_old;

  // Network lambda(s) = softplus(net(normalised s)).
  nn::Mlp<float> lambda_net;
  Eigen::VectorXf lambda_params, lambda_grad;
  nn::Adam<float> lambda_adam;
  nn::MlpCache<float> lambda_cache;
  Eigen::VectorXf pair_lambda;  // lambda(s_t) this iteration

  // GAIL discriminator on (normalised s, action features).
  nn::Mlp<float> disc;
  Eigen::VectorXf disc_params, disc_grad;
  nn::Adam<float> disc_adam;
  nn::MlpCache<float> disc_cache;
  Eigen::MatrixXf disc_policy, disc_demo, disc_mb, disc_d;

  int actionFeatures(const Policy& p) const { return p.discrete() ? p.actionSpace().size : p.actionSize(); }
  // Discriminator features of one pair: normalised observation rows of `input` and the action
  // (clipped to the Box, one-hot for Discrete).
  void discFeatures(const Policy& p, const Eigen::Ref<const Eigen::MatrixXf>& inputs,
                    const Eigen::Ref<const Eigen::MatrixXf>& actions, Eigen::MatrixXf& out) const {
    const int obs = p.observationSize();
    out.setZero(obs + actionFeatures(p), inputs.cols());
    out.topRows(obs) = inputs.topRows(obs);
    const auto& space = p.actionSpace();
    for (Eigen::Index j = 0; j < inputs.cols(); ++j) {
      if (p.discrete()) {
        out(obs + static_cast<int>(actions(0, j)), j) = 1.0f;
      } else {
        for (int i = 0; i < space.size; ++i) {
          out(obs + i, j) = static_cast<float>(
              std::min(std::max(static_cast<double>(actions(i, j)), space.low[i]), space.high[i]));
        }
      }
    }
  }
  // Tabular multipliers: the discrete state of each demonstrated observation, once visited.
  void resolveDemoStates(const Eigen::MatrixXd& obs) {
    for (Eigen::Index j = 0; j < obs.cols(); ++j) {
      if (demo_states[j] >= 0) continue;
      const auto it = observation_states.find(observationKey(obs.col(j)));
      if (it != observation_states.end()) demo_states[j] = it->second;
    }
  }
  // Collects c's slice of the buffer with `policy` (the trainer's for collector 0, else c's copy)
  // and `old` (the frozen model-correction policy or c's copy; null when not correcting).
  void collect(Collector& c, Policy& policy, const Policy* old, const TrainerConfig& config,
               int num_collectors, bool tabular, bool correcting_episodes) {
    const PpoConfig& ppo = config.ppo;
    RolloutBuffer& buf = buffer;
    const bool record = c.index > 0 && policy.config().normalize_observations;
    for (int t = c.begin; t < c.end; ++t) {
      if (c.need_reset) {
        c.env->reset(c.env_rng, c.step);
        c.need_reset = false;
        c.episode_return = 0.0;
        c.episode_discounted_return = 0.0;
        c.episode_discount = 1.0;
        c.episode_length = 0;
        c.episode_id = ++c.episodes_started * num_collectors + c.index;
        if (correcting_episodes) {
          old->makeInputs(c.step.observation, c.old_input);
          c.episode_old_value = old->value(c.old_input);
        }
        if (samplingAlpha()) c.episode_alpha = drawAlpha(c.alpha_rng);
      }
      if (policy.config().normalize_observations) {
        policy.normalizer().update(c.step.observation);
        if (record) c.observations.col(c.observed++) = c.step.observation;
      }
      if (tabular && c.step.discrete_state >= 0) {
        if (c.index == 0) {
          observation_states.emplace(observationKey(c.step.observation), c.step.discrete_state);
        } else {
          c.observation_states.emplace_back(observationKey(c.step.observation), c.step.discrete_state);
        }
      }
      policy.makeInputs(c.step.observation, inputAlpha(c), c.step_input);
      double log_prob = 0.0, value = 0.0;
      policy.act(c.step_input, c.policy_rng, false, c.env_action, c.raw_action, log_prob, value);
      buf.inputs.col(t) = c.step_input.col(0);
      buf.actions.col(t) = c.raw_action;
      buf.log_probs[t] = static_cast<float>(log_prob);
      buf.values[t] = static_cast<float>(value);
      buf.discrete_states[t] = c.step.discrete_state;
      buf.episode_ids[t] = c.episode_id;
      pair_alpha[t] = c.episode_alpha;

      c.env->step(c.env_action, c.step);
      ++c.episode_length;
      const double reward = c.step.reward;
      double learning_reward = reward;
      if (config.algorithm == Algorithm::PpoRs) learning_reward += config.reward_shaping(c.step);
      buf.rewards[t] = static_cast<float>(learning_reward);
      buf.env_rewards[t] = static_cast<float>(reward);
      c.episode_return += reward;
      c.episode_discounted_return += c.episode_discount * reward;
      c.episode_discount *= ppo.gamma;
      for (std::size_t k = 0; k < c.metric_sums.size() && k < c.step.metrics.size(); ++k) {
        c.metric_sums[k] += c.step.metrics[k];
      }
      if (c.step.diverged) ++c.divergences;
      const bool terminated = c.step.terminated || c.step.diverged;
      const bool truncated =
          !terminated &&
          (c.step.truncated || (ppo.max_episode_steps > 0 && c.episode_length >= ppo.max_episode_steps));
      buf.terminated[t] = terminated;
      buf.truncated[t] = truncated;
      buf.next_values[t] = 0.0f;
      if (truncated) {
        policy.makeInputs(c.step.observation, inputAlpha(c), c.step_input);
        buf.next_values[t] = static_cast<float>(policy.value(c.step_input));
      }
      if (old != nullptr) {
        // Q_old(s,a) = r + gamma V_old(s'): the old critic with the old (frozen) normaliser.
        double v_next = 0.0;
        if (!terminated) {
          old->makeInputs(c.step.observation, c.old_input);
          v_next = old->value(c.old_input);
        }
        q_old[t] = static_cast<float>(reward + ppo.gamma * v_next);
      }
      if (terminated || truncated) {
        c.finished_returns.push_back(c.episode_return);
        c.finished_lengths.push_back(c.episode_length);
        c.finished_discounted.push_back(c.episode_discounted_return);
        c.finished_ids.push_back(c.episode_id);
        c.finished_alpha.push_back(c.episode_alpha);
        if (correcting_episodes) c.finished_old_value.push_back(c.episode_old_value);
        c.need_reset = true;
      }
    }
    // Bootstrap values of the slice's non-final steps.
    for (int t = c.begin; t < c.end; ++t) {
      if (buf.episodeEnds(t)) continue;
      if (t + 1 < c.end) {
        buf.next_values[t] = buf.values[t + 1];
      } else {
        policy.makeInputs(c.step.observation, inputAlpha(c), c.step_input);
        buf.next_values[t] = static_cast<float>(policy.value(c.step_input));
      }
    }
  }

  double lambdaNetAt(const Eigen::Ref<const Eigen::MatrixXf>& normalised_obs) {
    const auto& z = lambda_net.forward(lambda_params.data(), normalised_obs, lambda_cache);
    return softplus(z(0, 0));
  }
};

namespace {
envs::Env& firstEnv(const std::vector<envs::Env*>& envs) {
  if (envs.empty() || envs.front() == nullptr) throw std::invalid_argument("Trainer: needs at least one env");
  return *envs.front();
}
}  // namespace

Trainer::Trainer(envs::Env& env, const TrainerConfig& config,
                 const data::DemonstrationDataset* demonstrations)
    : Trainer(std::vector<envs::Env*>{&env}, config, demonstrations) {}

Trainer::Trainer(const std::vector<envs::Env*>& envs, const TrainerConfig& config,
                 const data::DemonstrationDataset* demonstrations)
    : env_(firstEnv(envs)),
      config_(config),
      demonstrations_(demonstrations),
      impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  envs::Env& env = env_;
  const auto& ppo = config_.ppo;
  if (ppo.steps_per_iteration <= 0 || ppo.minibatch_size <= 0 || ppo.epochs <= 0) {
    throw std::invalid_argument("Trainer: steps_per_iteration, minibatch_size and epochs must be positive");
  }
  if (!(ppo.gamma >= 0 && ppo.gamma <= 1) || !(ppo.gae_lambda >= 0 && ppo.gae_lambda <= 1)) {
    throw std::invalid_argument("Trainer: gamma and gae_lambda must lie in [0, 1]");
  }
  const Algorithm alg = config_.algorithm;
  const bool needs_demos =
      alg == Algorithm::Rcbc || alg == Algorithm::Constrain2 || alg == Algorithm::PpoGail;
  if (needs_demos && (demonstrations == nullptr || demonstrations->empty())) {
    throw std::invalid_argument("Trainer: algorithm " + toString(alg) +
                                " needs a non-empty demonstration dataset");
  }
  if (ppo.normalize_rewards && (alg == Algorithm::Rcbc) &&
      (config_.rcbc.estimate == ConstraintEstimate::CriticQ || !config_.rcbc.correction_checkpoint.empty())) {
    throw std::invalid_argument(
        "Trainer: ppo.normalize_rewards rescales the critic; it cannot be combined with rcbc.estimate "
        "critic_q or "
        "rcbc.correction_checkpoint");
  }
  if (alg == Algorithm::Rcbc && config_.rcbc.estimate == ConstraintEstimate::DeterministicReturn &&
      (config_.rcbc.multiplier != MultiplierKind::Global || !config_.rcbc.correction_checkpoint.empty() ||
       !config_.rcbc.alpha_samples.empty())) {
    throw std::invalid_argument(
        "Trainer: rcbc.estimate deterministic_return gives one global estimate: it needs rcbc.multiplier "
        "global, no rcbc.correction_checkpoint and no rcbc.alpha_samples");
  }
  if (config_.rcbc.estimate_episodes < 1 || config_.rcbc.estimate_every < 1) {
    throw std::invalid_argument("Trainer: rcbc.estimate_episodes and rcbc.estimate_every must be >= 1");
  }
  if (alg == Algorithm::PpoRs && !config_.reward_shaping) {
    throw std::invalid_argument("Trainer: ppo_rs needs TrainerConfig::reward_shaping");
  }
  const envs::Space obs_space = env.observationSpace();
  const envs::Space act_space = env.actionSpace();
  const int num_collectors = static_cast<int>(envs.size());
  if (ppo.steps_per_iteration < num_collectors) {
    throw std::invalid_argument("Trainer: " + std::to_string(num_collectors) +
                                " envs need ppo.steps_per_iteration >= " + std::to_string(num_collectors));
  }
  m.collectors.resize(num_collectors);
  for (int i = 0; i < num_collectors; ++i) {
    Collector& c = m.collectors[i];
    if (envs[i] == nullptr) throw std::invalid_argument("Trainer: env " + std::to_string(i) + " is null");
    for (int j = 0; j < i; ++j) {
      if (envs[j] == envs[i])
        throw std::invalid_argument("Trainer: env " + std::to_string(i) + " is passed twice");
    }
    if (!sameSpace(envs[i]->observationSpace(), obs_space) || !sameSpace(envs[i]->actionSpace(), act_space) ||
        envs[i]->name() != env.name()) {
      throw std::invalid_argument("Trainer: env " + std::to_string(i) + " (" + envs[i]->name() +
                                  ") differs from env 0 (" + env.name() + ") in name or spaces");
    }
    c.index = i;
    c.env = envs[i];
    // Collector 0: the single-env trainer's streams; others: streams derived from those and i.
    auto stream = [&](std::uint64_t s) {
      return i == 0 ? deriveSeed(config_.seed, s) : deriveSeed(deriveSeed(config_.seed, s), i);
    };
    c.env_rng.seed(stream(1));
    c.policy_rng.seed(stream(2));
    c.alpha_rng.seed(stream(7));
  }
  m.batch_rng.seed(deriveSeed(config_.seed, 4));
  Rng init_rng(deriveSeed(config_.seed, 3));

  if (alg == Algorithm::Rcbc && !config_.rcbc.correction_checkpoint.empty()) {
    const nn::Checkpoint cp = nn::Checkpoint::load(config_.rcbc.correction_checkpoint);
    policy_ = Policy::load(cp);
    if (!sameSpace(policy_.actionSpace(), act_space) || policy_.observationSize() != obs_space.size) {
      throw std::invalid_argument("Trainer: correction checkpoint '" + config_.rcbc.correction_checkpoint +
                                  "' was trained for other observation/action spaces than env " + env.name());
    }
    policy_ = Policy(obs_space, act_space, policy_.config(), init_rng);  // real observation space
    const Policy loaded = Policy::load(cp);
    policy_.parameters() = loaded.parameters();
    policy_.normalizer() = loaded.normalizer();
    config_.policy = policy_.config();
    m.old_policy = std::make_unique<Policy>(policy_);
  } else {
    policy_ = Policy(obs_space, act_space, config_.policy, init_rng);
  }
  m.alpha = config_.rcbc.alpha;
  policy_.setAlpha(m.alpha);
  if (!config_.rcbc.alpha_samples.empty()) {
    if (alg != Algorithm::Rcbc || !policy_.config().alpha_conditioned ||
        config_.rcbc.multiplier == MultiplierKind::Network || m.old_policy != nullptr) {
      throw std::invalid_argument(
          "Trainer: rcbc.alpha_samples needs algorithm rcbc, policy.alpha_conditioned, the global or tabular "
          "multiplier and no correction checkpoint");
    }
    for (double a : config_.rcbc.alpha_samples) {
      if (!std::isfinite(a) || a < 0.0)
        throw std::invalid_argument("Trainer: alpha_samples must be finite and >= 0");
    }
    m.alpha_samples = config_.rcbc.alpha_samples;
    m.alpha_uniform = config_.rcbc.alpha_uniform;
  } else if (config_.rcbc.alpha_uniform) {
    throw std::invalid_argument(
        "Trainer: rcbc.alpha_uniform needs rcbc.alpha_samples (the range and the multiplier bins)");
  }

  if (demonstrations != nullptr && !demonstrations->empty()) {
    if (demonstrations->observationSize() != obs_space.size ||
        demonstrations->actionSize() != act_space.vectorSize()) {
      throw std::invalid_argument("Trainer: demonstrations have observation/action sizes " +
                                  std::to_string(demonstrations->observationSize()) + "/" +
                                  std::to_string(demonstrations->actionSize()) + ", env " + env.name() +
                                  " has " + std::to_string(obs_space.size) + "/" +
                                  std::to_string(act_space.vectorSize()));
    }
    m.demo_actions = demonstrations->actions().cast<float>();
    if (act_space.kind == envs::Space::Kind::Discrete) {
      for (Eigen::Index j = 0; j < m.demo_actions.cols(); ++j) {
        const float a = m.demo_actions(0, j);
        if (a < 0 || a >= static_cast<float>(act_space.size) || a != std::floor(a)) {
          throw std::invalid_argument("Trainer: demonstration " + std::to_string(j) + " has action " +
                                      std::to_string(a) + ", not an index of env " + env.name() + "'s " +
                                      std::to_string(act_space.size) + " actions");
        }
      }
    }
    m.demo_states.assign(demonstrations->size(), -1);
  }

  const int lambda_states = config_.rcbc.multiplier == MultiplierKind::Tabular ? env.numDiscreteStates() : 1;
  if (alg == Algorithm::Rcbc && config_.rcbc.multiplier == MultiplierKind::Tabular && lambda_states <= 0) {
    throw std::invalid_argument("Trainer: a tabular lambda needs a discrete env; " + env.name() +
                                " reports no discrete states (use multiplier: network)");
  }
  if (alg == Algorithm::Constrain2) {
    multiplier_ = LagrangeMultiplier(1, config_.constrain2.multiplier);
  } else if (m.samplingAlpha()) {
    // One lambda per alpha entry (global) or per (alpha entry, cell) (tabular): index k * S + s.
    m.lambda_cells = std::max(1, lambda_states);
    multiplier_ =
        LagrangeMultiplier(static_cast<int>(m.alpha_samples.size()) * m.lambda_cells, config_.rcbc.lagrange);
  } else {
    multiplier_ = LagrangeMultiplier(std::max(1, lambda_states), config_.rcbc.lagrange);
  }
  if (alg == Algorithm::Rcbc && config_.rcbc.multiplier == MultiplierKind::Network) {
    std::vector<int> sizes{obs_space.size};
    sizes.insert(sizes.end(), config_.rcbc.multiplier_hidden.begin(), config_.rcbc.multiplier_hidden.end());
    sizes.push_back(1);
    m.lambda_net = nn::Mlp<float>(sizes, nn::Activation::Tanh);
    m.lambda_params.resize(m.lambda_net.numParameters());
    Rng lambda_rng(deriveSeed(config_.seed, 6));
    m.lambda_net.initialize(m.lambda_params.data(), lambda_rng, std::sqrt(2.0), 0.01);
    // Output bias = softplus^-1(initial), so lambda(s) starts near the initial value everywhere.
    const double l0 = std::max(1e-3, config_.rcbc.lagrange.initial);
    m.lambda_params[m.lambda_params.size() - 1] = static_cast<float>(l0 + std::log(-std::expm1(-l0)));
    nn::AdamConfig acfg;
    acfg.learning_rate = config_.rcbc.multiplier_learning_rate;
    m.lambda_adam = nn::Adam<float>(m.lambda_net.numParameters(), acfg);
  }
  if (alg == Algorithm::PpoGail) {
    std::vector<int> sizes{obs_space.size + m.actionFeatures(policy_)};
    sizes.insert(sizes.end(), config_.gail.hidden_sizes.begin(), config_.gail.hidden_sizes.end());
    sizes.push_back(1);
    m.disc = nn::Mlp<float>(sizes, nn::Activation::Tanh);
    m.disc_params.resize(m.disc.numParameters());
    Rng disc_rng(deriveSeed(config_.seed, 5));
    m.disc.initialize(m.disc_params.data(), disc_rng, std::sqrt(2.0), 1.0);
    nn::AdamConfig acfg;
    acfg.learning_rate = config_.gail.learning_rate;
    m.disc_adam = nn::Adam<float>(m.disc.numParameters(), acfg);
  }

  nn::AdamConfig adam_cfg;
  adam_cfg.learning_rate = ppo.learning_rate;
  m.adam = nn::Adam<float>(policy_.numParameters(), adam_cfg);
  m.grad.resize(policy_.numParameters());
  m.buffer.reset(policy_.inputSize(), policy_.actionSize(), ppo.steps_per_iteration);
  for (Collector& c : m.collectors) c.raw_action.resize(policy_.actionSize());
  m.perm.resize(ppo.steps_per_iteration);
  m.pair_alpha.assign(ppo.steps_per_iteration, 0.0);
}

Trainer::~Trainer() = default;

void Trainer::setAlpha(double alpha) {
  if (!std::isfinite(alpha) || alpha < 0.0) {
    throw std::invalid_argument("Trainer::setAlpha: alpha must be finite and >= 0, got " +
                                std::to_string(alpha));
  }
  impl_->alpha = alpha;
  policy_.setAlpha(alpha);
}
double Trainer::alpha() const { return impl_->alpha; }
int Trainer::numEnvs() const { return static_cast<int>(impl_->collectors.size()); }
double Trainer::threshold() const { return impl_->alpha * config_.rcbc.r_max; }

std::vector<double> Trainer::lambdaPerAlpha() const {
  const Impl& m = *impl_;
  std::vector<double> out;
  if (!m.samplingAlpha() || config_.rcbc.multiplier == MultiplierKind::Network) return out;
  for (std::size_t k = 0; k < m.alpha_samples.size(); ++k) {
    double sum = 0.0;
    for (int s = 0; s < m.lambda_cells; ++s)
      sum += multiplier_.value(m.alphaLambdaIndex(static_cast<int>(k), s));
    out.push_back(sum / m.lambda_cells);
  }
  return out;
}

double Trainer::lambdaAt(const Eigen::VectorXd& observation, int discrete_state) const {
  if (config_.algorithm == Algorithm::Rcbc && config_.rcbc.multiplier == MultiplierKind::Network) {
    // The same input as in training: the policy's (optionally normalised) observation rows.
    Eigen::MatrixXf in;
    policy_.makeInputs(observation, in);
    return impl_->lambdaNetAt(in.topRows(policy_.observationSize()));
  }
  if (impl_->samplingAlpha()) {
    return impl_->binLambda(multiplier_, impl_->nearestAlpha(impl_->alpha), discrete_state);
  }
  if (multiplier_.numStates() > 1) {
    return discrete_state >= 0 ? multiplier_.value(discrete_state) : multiplier_.config().initial;
  }
  return multiplier_.value();
}

EvaluationResult Trainer::evaluate(envs::Env& env, int episodes, std::uint64_t seed, int max_steps) {
  for (Collector& c : impl_->collectors) {
    if (&env == c.env) c.need_reset = true;
  }
  return evaluatePolicy(policy_, env, episodes, seed, max_steps);
}

IterationStats Trainer::iterate() {
  Impl& m = *impl_;
  const PpoConfig& ppo = config_.ppo;
  const RcbcConfig& rc = config_.rcbc;
  const Algorithm alg = config_.algorithm;
  const bool rcbc = alg == Algorithm::Rcbc;
  const bool tabular = rcbc && rc.multiplier == MultiplierKind::Tabular;
  const bool network = rcbc && rc.multiplier == MultiplierKind::Network;
  const bool correcting = rcbc && m.old_policy != nullptr;
  const int obs_size = policy_.observationSize();
  RolloutBuffer& buf = m.buffer;
  const int T = ppo.steps_per_iteration;
  IterationStats stats;
  stats.iteration = ++iteration_;
  stats.metric_names = env_.metricNames();
  stats.metric_means.assign(stats.metric_names.size(), 0.0);
  stats.alpha = m.alpha;
  const auto t_collect = Clock::now();

  // ---- Collection -------------------------------------------------------------------------
  const bool correcting_episodes = correcting && rc.estimate == ConstraintEstimate::DiscountedEpisodeReturn;
  if (correcting) m.q_old.resize(T);
  const int N = static_cast<int>(m.collectors.size());
  for (int i = 0, begin = 0; i < N; ++i) {
    Collector& c = m.collectors[i];
    c.begin = begin;
    c.end = begin + T / N + (i < T % N ? 1 : 0);
    begin = c.end;
    c.finished_returns.clear();
    c.finished_discounted.clear();
    c.finished_old_value.clear();
    c.finished_lengths.clear();
    c.finished_alpha.clear();
    c.finished_ids.clear();
    c.metric_sums.assign(stats.metric_names.size(), 0.0);
    c.divergences = 0;
    c.error = nullptr;
    buf.cut[c.end - 1] = i + 1 < N ? 1 : 0;
    if (i > 0) {
      if (c.policy == nullptr) {
        c.policy = std::make_unique<Policy>(policy_);
      } else {
        *c.policy = policy_;
      }
      if (correcting && c.old_policy == nullptr) c.old_policy = std::make_unique<Policy>(*m.old_policy);
      c.observations.resize(obs_size, c.end - c.begin);
      c.observed = 0;
      c.observation_states.clear();
    }
  }
  auto run_collector = [&](Collector& c) {
    try {
      Policy& p = c.index == 0 ? policy_ : *c.policy;
      const Policy* old = !correcting ? nullptr : (c.index == 0 ? m.old_policy.get() : c.old_policy.get());
      m.collect(c, p, old, config_, N, tabular, correcting_episodes);
    } catch (...) {
      c.error = std::current_exception();
    }
  };
  if (N == 1) {
    run_collector(m.collectors[0]);
  } else {
    std::vector<std::thread> threads;
    threads.reserve(N - 1);
    for (int i = 1; i < N; ++i) threads.emplace_back(run_collector, std::ref(m.collectors[i]));
    run_collector(m.collectors[0]);
    for (auto& th : threads) th.join();
  }
  for (const Collector& c : m.collectors) {
    if (c.error) std::rethrow_exception(c.error);
  }
  buf.size = T;
  // Merge in collector order (deterministic for a fixed seed and number of envs).
  std::vector<double> finished_returns;
  std::vector<int> finished_lengths;
  std::vector<double> finished_discounted;
  std::unordered_map<long long, double> finished_by_id;      // the constraint's return per episode
  std::unordered_map<long long, double> finished_old_value;  // correction: V_old(s0) per episode
  std::vector<double> finished_alpha;
  for (Collector& c : m.collectors) {
    for (std::size_t e = 0; e < c.finished_returns.size(); ++e) {
      finished_returns.push_back(c.finished_returns[e]);
      finished_lengths.push_back(c.finished_lengths[e]);
      finished_discounted.push_back(c.finished_discounted[e]);
      finished_by_id[c.finished_ids[e]] = rc.estimate == ConstraintEstimate::DiscountedEpisodeReturn
                                              ? c.finished_discounted[e]
                                              : c.finished_returns[e];
      finished_alpha.push_back(c.finished_alpha[e]);
      if (correcting_episodes) finished_old_value[c.finished_ids[e]] = c.finished_old_value[e];
    }
    for (std::size_t k = 0; k < stats.metric_means.size(); ++k) stats.metric_means[k] += c.metric_sums[k];
    stats.divergences += c.divergences;
    if (c.index > 0) {
      for (int j = 0; j < c.observed; ++j) policy_.normalizer().update(c.observations.col(j));
      for (auto& [key, state] : c.observation_states) m.observation_states.emplace(std::move(key), state);
    }
  }
  // Deterministic constraint estimate: the policy that collected this iteration, mean action,
  // on the training env (its episode in progress is abandoned); every step counts.
  stats.estimate_return = kNaN;
  const bool deterministic_estimate =
      rcbc && rc.estimate == ConstraintEstimate::DeterministicReturn && iteration_ % rc.estimate_every == 0;
  if (deterministic_estimate) {
    const EvaluationResult e =
        evaluatePolicy(policy_, env_, rc.estimate_episodes,
                       deriveSeed(deriveSeed(config_.seed, 8), iteration_), ppo.max_episode_steps);
    m.collectors[0].need_reset = true;
    for (int length : e.lengths) stats.estimate_steps += length;
    stats.divergences += e.divergences;
    stats.estimate_return = e.meanReturn();
  }
  env_steps_ += T + stats.estimate_steps;
  for (double& v : stats.metric_means) v /= T;
  stats.env_steps = env_steps_;
  stats.episodes = static_cast<int>(finished_returns.size());
  stats.mean_episode_return = kNaN;
  stats.mean_episode_length = kNaN;
  if (!finished_returns.empty()) {
    double s = 0, l = 0;
    for (std::size_t i = 0; i < finished_returns.size(); ++i) {
      s += finished_returns[i];
      l += finished_lengths[i];
    }
    stats.mean_episode_return = s / finished_returns.size();
    stats.mean_episode_length = l / finished_returns.size();
  }
  stats.collect_seconds = secondsSince(t_collect);
  const auto t_update = Clock::now();

  // Demonstration inputs with the current normaliser and alpha.
  const bool use_demos = demonstrations_ != nullptr && !demonstrations_->empty();
  if (use_demos) policy_.makeInputs(demonstrations_->observations(), m.alpha, m.demo_inputs);
  const int D = use_demos ? demonstrations_->size() : 0;

  // ---- GAIL: discriminator update and learning reward -------------------------------------
  if (alg == Algorithm::PpoGail) {
    m.discFeatures(policy_, buf.inputs.leftCols(T), buf.actions.leftCols(T), m.disc_policy);
    m.discFeatures(policy_, m.demo_inputs, m.demo_actions, m.disc_demo);
    const int mbs = std::min(config_.gail.minibatch_size, T);
    double loss_sum = 0.0;
    int loss_count = 0;
    for (int epoch = 0; epoch < config_.gail.epochs; ++epoch) {
      for (int i = 0; i < T; ++i) m.perm[i] = i;
      shuffle(m.perm, m.batch_rng);
      for (int start = 0; start + mbs <= T; start += mbs) {
        const int features = static_cast<int>(m.disc_policy.rows());
        m.disc_mb.resize(features, 2 * mbs);
        for (int k = 0; k < mbs; ++k) {
          m.disc_mb.col(k) = m.disc_policy.col(m.perm[start + k]);
          m.disc_mb.col(mbs + k) = m.disc_demo.col(uniformIndex(m.batch_rng, D));
        }
        const auto& z = m.disc.forward(m.disc_params.data(), m.disc_mb, m.disc_cache);
        m.disc_d.resize(1, 2 * mbs);
        double loss = 0.0;
        for (int k = 0; k < 2 * mbs; ++k) {
          const double zk = z(0, k);
          const bool demo = k >= mbs;  // label 1 for demonstrations
          loss += demo ? softplus(-zk) : softplus(zk);
          m.disc_d(0, k) = static_cast<float>((sigmoid(zk) - (demo ? 1.0 : 0.0)) / mbs);
        }
        loss_sum += loss / mbs;
        ++loss_count;
        m.disc_grad.setZero(m.disc.numParameters());
        m.disc.backward(m.disc_params.data(), m.disc_cache, m.disc_d, m.disc_grad.data());
        m.disc_adam.step(m.disc_params, m.disc_grad);
      }
    }
    stats.discriminator_loss = loss_count ? loss_sum / loss_count : kNaN;
    const auto& z = m.disc.forward(m.disc_params.data(), m.disc_policy, m.disc_cache);
    for (int t = 0; t < T; ++t) {
      buf.rewards[t] = static_cast<float>(buf.env_rewards[t] + config_.gail.beta * softplus(z(0, t)));
    }
  }

  if (ppo.normalize_rewards) {
    // Sequential over each collector's slice, carrying its env's discounted return across
    // iterations; one set of statistics.
    Eigen::Matrix<double, 1, 1> ret;
    for (Collector& c : m.collectors) {
      for (int t = c.begin; t < c.end; ++t) {
        c.running_return = c.running_return * ppo.gamma + buf.rewards[t];
        ret(0) = c.running_return;
        m.return_stats.update(ret);
        const double scale = 1.0 / std::sqrt(m.return_stats.variance()[0] + 1e-8);
        buf.rewards[t] = static_cast<float>(std::clamp(buf.rewards[t] * scale, -10.0, 10.0));
        if (buf.episodeEnds(t)) c.running_return = 0.0;
      }
    }
  }
  buf.computeAdvantages(ppo.gamma, ppo.gae_lambda);

  // ---- Reward constraint and multiplier update --------------------------------------------
  // Global estimate (always reported); per-pair estimates for state-dependent multipliers.
  stats.threshold = threshold();
  stats.constraint = kNaN;
  std::vector<double> pair_c(T, kNaN);  // per-pair C (NaN: no estimate)
  std::vector<double> alpha_c;          // alpha-conditioned training: C per alpha entry (normalised)
  std::vector<int> alpha_count;
  if (m.samplingAlpha()) {
    const int K = static_cast<int>(m.alpha_samples.size());
    alpha_c.assign(K, 0.0);
    alpha_count.assign(K, 0);
    double c_sum = 0.0, threshold_sum = 0.0;
    const bool discounted = rc.estimate == ConstraintEstimate::DiscountedEpisodeReturn;
    for (std::size_t e = 0; e < finished_returns.size(); ++e) {
      const int k = m.nearestAlpha(finished_alpha[e]);
      const double r_hat = finished_alpha[e] * rc.r_max;  // the episode's own threshold
      const double g = discounted ? finished_discounted[e] : finished_returns[e];
      alpha_c[k] += g - r_hat;
      ++alpha_count[k];
      c_sum += g - r_hat;
      threshold_sum += r_hat;
    }
    // Tabular: each pair's C against its own episode's threshold alpha * r_max.
    if (tabular) {
      for (int t = 0; t < T; ++t) {
        const auto it = finished_by_id.find(buf.episode_ids[t]);
        if (it != finished_by_id.end()) pair_c[t] = it->second - m.pair_alpha[t] * rc.r_max;
      }
    }
    for (int k = 0; k < K; ++k) {
      if (alpha_count[k] > 0)
        alpha_c[k] /= alpha_count[k] * constraintScale(rc, m.alpha_samples[k] * rc.r_max);
    }
    if (!finished_returns.empty()) {
      stats.constraint = c_sum / finished_returns.size();
      stats.threshold = threshold_sum / finished_returns.size();
    }
  } else if (correcting_episodes) {
    // Eq. 7 at the episode's first pair: G_gamma(episode) >= alpha * V_old(s0).
    double c_sum = 0.0, v_sum = 0.0;
    for (const auto& [id, v0] : finished_old_value) {
      c_sum += finished_by_id[id] - m.alpha * v0;
      v_sum += v0;
    }
    if (!finished_old_value.empty()) {
      stats.constraint = c_sum / static_cast<double>(finished_old_value.size());
      stats.threshold = m.alpha * v_sum / static_cast<double>(finished_old_value.size());
    }
    for (int t = 0; t < T; ++t) {
      const auto it = finished_old_value.find(buf.episode_ids[t]);
      if (it != finished_old_value.end()) pair_c[t] = finished_by_id[it->first] - m.alpha * it->second;
    }
  } else if (correcting) {
    double c_sum = 0.0, q_old_sum = 0.0;
    for (int t = 0; t < T; ++t) {
      pair_c[t] = buf.returns[t] - m.alpha * m.q_old[t];
      c_sum += pair_c[t];
      q_old_sum += m.q_old[t];
    }
    stats.constraint = c_sum / T;
    stats.threshold = m.alpha * q_old_sum / T;
  } else if (rc.estimate == ConstraintEstimate::CriticQ) {
    double q_sum = 0.0;
    for (int t = 0; t < T; ++t) {
      pair_c[t] = buf.returns[t] - stats.threshold;
      q_sum += buf.returns[t];
    }
    stats.constraint = q_sum / T - stats.threshold;
  } else if (rcbc && rc.estimate == ConstraintEstimate::DeterministicReturn) {
    stats.constraint = stats.estimate_return - stats.threshold;  // NaN between estimates
  } else {
    if (!finished_returns.empty()) {
      double g = stats.mean_episode_return;
      if (rc.estimate == ConstraintEstimate::DiscountedEpisodeReturn) {
        g = 0.0;
        for (double d : finished_discounted) g += d;
        g /= static_cast<double>(finished_discounted.size());
      }
      stats.constraint = g - stats.threshold;
    }
    for (int t = 0; t < T; ++t) {
      const auto it = finished_by_id.find(buf.episode_ids[t]);
      if (it != finished_by_id.end()) pair_c[t] = it->second - stats.threshold;
    }
  }
  const double scale = constraintScale(rc, stats.threshold);

  if (rcbc) {
    if (m.samplingAlpha() && tabular) {
      std::vector<double> c_sum(multiplier_.numStates(), 0.0);
      std::vector<int> count(multiplier_.numStates(), 0);
      for (int t = 0; t < T; ++t) {
        const int s = buf.discrete_states[t];
        if (s < 0 || !std::isfinite(pair_c[t])) continue;
        const int k = m.nearestAlpha(m.pair_alpha[t]);
        const int i = m.alphaLambdaIndex(k, s);
        c_sum[i] += pair_c[t] / constraintScale(rc, m.alpha_samples[k] * rc.r_max);
        ++count[i];
      }
      for (int i = 0; i < multiplier_.numStates(); ++i) {
        if (count[i] > 0) c_sum[i] /= count[i];
      }
      multiplier_.update(c_sum, count);
    } else if (m.samplingAlpha()) {
      multiplier_.update(alpha_c, alpha_count);
    } else if (tabular) {
      std::vector<double> c_sum(multiplier_.numStates(), 0.0);
      std::vector<int> count(multiplier_.numStates(), 0);
      for (int t = 0; t < T; ++t) {
        const int s = buf.discrete_states[t];
        if (s < 0 || s >= multiplier_.numStates() || !std::isfinite(pair_c[t])) continue;
        c_sum[s] += pair_c[t];
        ++count[s];
      }
      for (int s = 0; s < multiplier_.numStates(); ++s) {
        if (count[s] > 0) c_sum[s] /= count[s] * scale;
      }
      multiplier_.update(c_sum, count);
    } else if (network) {
      // Minimise mean_t lambda(s_t) * C_t / scale over the pairs with an estimate.
      std::vector<int> idx;
      for (int t = 0; t < T; ++t) {
        if (std::isfinite(pair_c[t])) idx.push_back(t);
      }
      if (!idx.empty()) {
        Eigen::MatrixXf in(obs_size, idx.size());
        for (std::size_t k = 0; k < idx.size(); ++k) in.col(k) = buf.inputs.col(idx[k]).head(obs_size);
        Eigen::MatrixXf dz(1, idx.size());
        for (int epoch = 0; epoch < rc.multiplier_epochs; ++epoch) {
          const auto& z = m.lambda_net.forward(m.lambda_params.data(), in, m.lambda_cache);
          for (std::size_t k = 0; k < idx.size(); ++k) {
            dz(0, k) = static_cast<float>(sigmoid(z(0, k)) * pair_c[idx[k]] / (scale * idx.size()));
          }
          m.lambda_grad.setZero(m.lambda_net.numParameters());
          m.lambda_net.backward(m.lambda_params.data(), m.lambda_cache, dz, m.lambda_grad.data());
          m.lambda_adam.step(m.lambda_params, m.lambda_grad);
        }
      }
    } else if (std::isfinite(stats.constraint)) {
      multiplier_.update(stats.constraint / scale);
    }
  } else if (alg == Algorithm::Constrain2) {
    Eigen::RowVectorXf lp;
    policy_.logProbs(m.demo_inputs, m.demo_actions, lp);
    const double nll = -static_cast<double>(lp.mean());
    multiplier_.update(config_.constrain2.epsilon - nll);
  }

  // Per-pair multiplier values for this update.
  m.pair_lambda.resize(T);
  if (use_demos) m.demo_lambda.resize(D);
  if (network) {
    Eigen::MatrixXf in = buf.inputs.topRows(obs_size);
    const auto& z = m.lambda_net.forward(m.lambda_params.data(), in, m.lambda_cache);
    for (int t = 0; t < T; ++t) m.pair_lambda[t] = static_cast<float>(softplus(z(0, t)));
    if (use_demos) {
      Eigen::MatrixXf din = m.demo_inputs.topRows(obs_size);
      const auto& zd = m.lambda_net.forward(m.lambda_params.data(), din, m.lambda_cache);
      for (int j = 0; j < D; ++j) m.demo_lambda[j] = static_cast<float>(softplus(zd(0, j)));
    }
  } else if (m.samplingAlpha()) {
    for (int t = 0; t < T; ++t) {
      m.pair_lambda[t] = static_cast<float>(
          m.binLambda(multiplier_, m.nearestAlpha(m.pair_alpha[t]), buf.discrete_states[t]));
    }
    // demo_lambda unused: each BC sample draws its own alpha entry below (tabular: the cell of
    // the demonstrated state, resolved here).
    if (tabular) m.resolveDemoStates(demonstrations_->observations());
  } else if (tabular) {
    for (int t = 0; t < T; ++t) {
      const int s = buf.discrete_states[t];
      m.pair_lambda[t] = static_cast<float>(s >= 0 ? multiplier_.value(s) : multiplier_.config().initial);
    }
    m.resolveDemoStates(demonstrations_->observations());
    for (int j = 0; j < D; ++j) {
      // A demonstrated state never visited carries no constraint information: initial lambda.
      m.demo_lambda[j] = static_cast<float>(m.demo_states[j] >= 0 ? multiplier_.value(m.demo_states[j])
                                                                  : multiplier_.config().initial);
    }
  } else {
    m.pair_lambda.setConstant(static_cast<float>(multiplier_.value()));
    if (use_demos) m.demo_lambda.setConstant(static_cast<float>(multiplier_.value()));
  }
  stats.lambda = rcbc ? static_cast<double>(m.pair_lambda.mean()) : 0.0;
  stats.mu = alg == Algorithm::Constrain2 ? multiplier_.value() : 0.0;

  // ---- PPO epochs over minibatches (with BC minibatches alongside) -------------------------
  const bool with_bc = (rcbc || alg == Algorithm::Constrain2) && use_demos;
  const int bc_size =
      alg == Algorithm::Constrain2 ? config_.constrain2.bc_minibatch_size : rc.bc_minibatch_size;
  const double smoothing = rcbc && policy_.discrete() ? rc.bc_label_smoothing : 0.0;
  LossCoefficients coef;
  coef.clip_range = ppo.clip_range;
  coef.value_coef = ppo.value_coef;
  coef.entropy_coef = ppo.entropy_coef;
  const int mbs = std::min(ppo.minibatch_size, T);
  double sum_policy = 0, sum_value = 0, sum_entropy = 0, sum_bc = 0, sum_kl = 0, sum_clip = 0, sum_trim = 0;
  m.bc.trim = rcbc ? rc.bc_trim : 0.0;
  m.bc.min_log_std =
      rcbc && rc.bc_min_std > 0.0 ? std::log(rc.bc_min_std) : -std::numeric_limits<double>::infinity();
  int batches = 0;
  for (int epoch = 0; epoch < ppo.epochs; ++epoch) {
    for (int i = 0; i < T; ++i) m.perm[i] = i;
    shuffle(m.perm, m.batch_rng);
    for (int start = 0; start < T; start += mbs) {
      const int n = std::min(mbs, T - start);
      PpoBatch<float>& b = m.mb;
      b.inputs.resize(policy_.inputSize(), n);
      b.actions.resize(policy_.actionSize(), n);
      b.old_log_probs.resize(n);
      b.advantages.resize(n);
      b.returns.resize(n);
      for (int k = 0; k < n; ++k) {
        const int t = m.perm[start + k];
        b.inputs.col(k) = buf.inputs.col(t);
        b.actions.col(k) = buf.actions.col(t);
        b.old_log_probs[k] = buf.log_probs[t];
        b.advantages[k] = buf.advantages[t];
        b.returns[k] = buf.returns[t];
      }
      if (ppo.normalize_advantages && n > 1) {
        const double mean = b.advantages.mean();
        const double var = (b.advantages.array() - static_cast<float>(mean)).square().sum() / (n - 1);
        b.advantages =
            ((b.advantages.array() - static_cast<float>(mean)) / static_cast<float>(std::sqrt(var) + 1e-8))
                .matrix();
      }
      if (rcbc) {
        b.actor_weights.resize(n);
        for (int k = 0; k < n; ++k) {
          const float l = m.pair_lambda[m.perm[start + k]];
          b.actor_weights[k] = l / (l + 1.0f);
        }
      } else if (alg == Algorithm::Constrain2) {
        const float mu = static_cast<float>(multiplier_.value());
        b.actor_weights.setConstant(n, 1.0f / (mu + 1.0f));
      } else {
        b.actor_weights.resize(0);
      }
      if (with_bc) {
        BcBatch<float>& c = m.bc;
        c.inputs.resize(policy_.inputSize(), bc_size);
        c.actions.resize(policy_.actionSize(), bc_size);
        c.weights.resize(bc_size);
        for (int k = 0; k < bc_size; ++k) {
          const int j = uniformIndex(m.batch_rng, D);
          c.inputs.col(k) = m.demo_inputs.col(j);
          c.actions.col(k) = m.demo_actions.col(j);
          if (smoothing > 0.0 && static_cast<double>(m.batch_rng() >> 11) * 0x1.0p-53 < smoothing) {
            c.actions(0, k) = static_cast<float>(uniformIndex(m.batch_rng, policy_.actionSpace().size));
          }
          float l = 0.0f;
          if (m.samplingAlpha()) {
            const double a = m.drawAlpha(m.batch_rng);
            c.inputs(obs_size, k) = static_cast<float>(a);
            l = static_cast<float>(m.binLambda(multiplier_, m.nearestAlpha(a), m.demo_states[j]));
          } else {
            l = m.demo_lambda[j];
          }
          c.weights[k] = rcbc ? 1.0f / (l + 1.0f) : l / (l + 1.0f);
        }
      }
      const LossReport r = policy_.lossAndGradient(&b, with_bc ? &m.bc : nullptr, coef, m.grad);
      nn::clipGradientNorm<float>(m.grad, ppo.max_grad_norm);
      m.adam.step(policy_.parameters(), m.grad);
      sum_policy += r.policy_loss;
      sum_value += r.value_loss;
      sum_entropy += r.entropy;
      sum_bc += r.bc_nll;
      sum_trim += r.bc_trimmed;
      sum_kl += r.approx_kl;
      sum_clip += r.clip_fraction;
      ++batches;
    }
  }
  stats.policy_loss = sum_policy / batches;
  stats.value_loss = sum_value / batches;
  stats.entropy = sum_entropy / batches;
  stats.bc_loss = with_bc ? sum_bc / batches : kNaN;
  stats.bc_trimmed = with_bc ? sum_trim / batches : 0.0;
  if (!with_bc && use_demos) {
    Eigen::RowVectorXf lp;
    policy_.logProbs(m.demo_inputs, m.demo_actions, lp);
    stats.bc_loss = -static_cast<double>(lp.mean());
  }
  stats.approx_kl = sum_kl / batches;
  stats.clip_fraction = sum_clip / batches;
  stats.update_seconds = secondsSince(t_update);
  const double wall = stats.collect_seconds + stats.update_seconds;
  stats.steps_per_second = wall > 0 ? static_cast<double>(T + stats.estimate_steps) / wall : 0.0;
  return stats;
}

void Trainer::save(const std::string& path, const std::map<std::string, std::string>& extra_metadata) const {
  const Impl& m = *impl_;
  nn::Checkpoint cp;
  policy_.save(cp, "policy/");
  multiplier_.save(cp, "multiplier/");
  if (m.lambda_params.size() > 0) cp.addTensor("lambda_network/parameters", m.lambda_params);
  cp.addTensor("adam/m", m.adam.firstMoment());
  cp.addTensor("adam/v", m.adam.secondMoment());
  cp.addScalar("adam/t", static_cast<double>(m.adam.stepCount()));
  if (m.disc_params.size() > 0) cp.addTensor("discriminator/parameters", m.disc_params);
  cp.setMeta("algorithm", toString(config_.algorithm));
  cp.setMeta("env", env_.name());
  cp.setMeta("alpha", m.alpha);
  cp.setMeta("r_max", config_.rcbc.r_max);
  cp.setMeta("threshold", threshold());
  cp.setMeta("alpha_conditioned", policy_.config().alpha_conditioned ? "true" : "false");
  cp.setMeta("multiplier_kind", toString(config_.rcbc.multiplier));
  if (m.samplingAlpha()) {
    std::string list;
    for (double a : m.alpha_samples) list += (list.empty() ? "" : ",") + std::to_string(a);
    cp.setMeta("alpha_samples", list);
    cp.setMeta("alpha_sampling", m.alpha_uniform ? "uniform" : "list");
  }
  cp.setMeta("seed", std::to_string(config_.seed));
  cp.setMeta("iteration", std::to_string(iteration_));
  cp.setMeta("env_steps", std::to_string(env_steps_));
  cp.setMeta("observation_size", std::to_string(policy_.observationSize()));
  cp.setMeta("action_size", std::to_string(policy_.actionSpace().size));
  cp.setMeta("action_kind", policy_.discrete() ? "discrete" : "box");
  for (const auto& [k, v] : extra_metadata) cp.setMeta(k, v);
  cp.save(path);
}

void Trainer::load(const std::string& path) {
  Impl& m = *impl_;
  const nn::Checkpoint cp = nn::Checkpoint::load(path);
  const Policy loaded = Policy::load(cp, "policy/");
  if (loaded.numParameters() != policy_.numParameters() ||
      !sameSpace(loaded.actionSpace(), policy_.actionSpace()) ||
      loaded.observationSize() != policy_.observationSize() || loaded.inputSize() != policy_.inputSize()) {
    const auto layout = [](const Policy& p) {
      return std::to_string(p.observationSize()) + " observations, " + std::to_string(p.inputSize()) +
             " inputs, " + std::to_string(p.actionSpace().size) + " actions, " +
             std::to_string(p.numParameters()) + " parameters";
    };
    throw std::runtime_error("checkpoint '" + path + "': policy does not match this trainer (env " +
                             env_.name() + ": " + layout(policy_) + "; the checkpoint has " + layout(loaded) +
                             "); use a checkpoint trained on this env with the same policy settings "
                             "(hidden_sizes, alpha_conditioned), or train without it");
  }
  policy_.parameters() = loaded.parameters();
  policy_.normalizer() = loaded.normalizer();
  if (cp.hasTensor("multiplier/lambda") && cp.tensor("multiplier/lambda").rows == multiplier_.numStates()) {
    multiplier_.load(cp, "multiplier/");
  }
  if (m.lambda_params.size() > 0 && cp.hasTensor("lambda_network/parameters")) {
    m.lambda_params =
        cp.tensor("lambda_network/parameters", m.lambda_params.size(), 1).matrix().cast<float>();
  }
  if (m.disc_params.size() > 0 && cp.hasTensor("discriminator/parameters")) {
    m.disc_params = cp.tensor("discriminator/parameters", m.disc_params.size(), 1).matrix().cast<float>();
  }
  if (cp.hasTensor("adam/m")) {
    const auto n = policy_.numParameters();
    m.adam.setState(static_cast<long long>(cp.scalar("adam/t")),
                    cp.tensor("adam/m", n, 1).matrix().cast<float>(),
                    cp.tensor("adam/v", n, 1).matrix().cast<float>());
  }
  setAlpha(cp.metaDouble("alpha"));
  iteration_ = static_cast<int>(cp.metaDouble("iteration"));
  env_steps_ = static_cast<long long>(cp.metaDouble("env_steps"));
  for (Collector& c : m.collectors) c.need_reset = true;
}

}  // namespace rcbc::rl
