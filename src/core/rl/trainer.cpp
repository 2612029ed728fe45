#include "rcbc/rl/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/algorithm.h"
#include "rcbc/rl/return_normalizer.h"

namespace rcbc::rl {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

envs::Env& firstEnv(const std::vector<envs::Env*>& envs) {
  if (envs.empty() || envs.front() == nullptr) throw std::invalid_argument("Trainer: needs at least one env");
  return *envs.front();
}

void checkConfig(const TrainerConfig& config, int num_envs) {
  const PpoConfig& ppo = config.ppo;
  if (ppo.steps_per_iteration <= 0 || ppo.minibatch_size <= 0 || ppo.epochs <= 0) {
    throw std::invalid_argument("Trainer: steps_per_iteration, minibatch_size and epochs must be positive");
  }
  if (!(ppo.gamma >= 0 && ppo.gamma <= 1) || !(ppo.gae_lambda >= 0 && ppo.gae_lambda <= 1)) {
    throw std::invalid_argument("Trainer: gamma and gae_lambda must lie in [0, 1]");
  }
  if (config.rcbc.estimate_episodes < 1 || config.rcbc.estimate_every < 1) {
    throw std::invalid_argument("Trainer: rcbc.estimate_episodes and rcbc.estimate_every must be >= 1");
  }
  if (config.rcbc.alpha_uniform && config.rcbc.alpha_samples.empty()) {
    throw std::invalid_argument(
        "Trainer: rcbc.alpha_uniform needs rcbc.alpha_samples (the range and the multiplier bins)");
  }
  if (ppo.steps_per_iteration < num_envs) {
    throw std::invalid_argument("Trainer: " + std::to_string(num_envs) +
                                " envs need ppo.steps_per_iteration >= " + std::to_string(num_envs));
  }
}

}  // namespace

Trainer::Trainer(envs::Env& env, const TrainerConfig& config,
                 const data::DemonstrationDataset* demonstrations)
    : Trainer(std::vector<envs::Env*>{&env}, config, demonstrations) {}

Trainer::Trainer(const std::vector<envs::Env*>& envs, const TrainerConfig& config,
                 const data::DemonstrationDataset* demonstrations, RemoteSlices* remote)
    : env_(firstEnv(envs)), config_(config), no_multiplier_(1, config.rcbc.lagrange) {
  const AlgorithmEntry& entry = AlgorithmRegistry::instance().find(config_.algorithm);
  if (entry.needs_demonstrations && (demonstrations == nullptr || demonstrations->empty())) {
    throw std::invalid_argument("Trainer: algorithm " + entry.name +
                                " needs a non-empty demonstration dataset");
  }
  checkConfig(config_, static_cast<int>(envs.size()) + (remote != nullptr ? remote->count() : 0));
  collector_ = std::make_unique<RolloutCollector>(envs, config_.seed, config_.ppo.gamma,
                                                  config_.ppo.max_episode_steps, remote);
  batch_rng_.seed(deriveSeed(config_.seed, 4));
  Rng init_rng(deriveSeed(config_.seed, 3));
  policy_ = Policy(env_.observationSpace(), env_.actionSpace(), config_.policy, init_rng);
  if (const auto n = config_.ppo.smoothness_weights.size();
      n > 0 && n != static_cast<std::size_t>(env_.actionSpace().size)) {
    throw std::invalid_argument(
        "Trainer: ppo.smoothness_weights has " + std::to_string(n) + " entries; env " + env_.name() +
        "'s policy has " + std::to_string(env_.actionSpace().size) + " action outputs (one weight each)");
  }
  if (!config_.start_checkpoint.empty()) startFromCheckpoint(config_.start_checkpoint);
  demonstrations_ = DemonstrationInputs(demonstrations, env_);
  const AlgorithmContext context{config_,
                                 policy_,
                                 env_,
                                 demonstrations_,
                                 &batch_rng_,
                                 [this](int episodes, std::uint64_t seed, int max_steps) {
                                   collector_->abandonEpisodes(&env_);
                                   return evaluatePolicy(policy_, env_, episodes, seed, max_steps);
                                 }};
  algorithm_ = entry.make(context);
  if (!config_.rcbc.alpha_samples.empty() && !algorithm_->trainsAlphaConditioned()) {
    throw std::invalid_argument(
        "Trainer: rcbc.alpha_samples needs algorithm rcbc, policy.alpha_conditioned, the global or tabular "
        "multiplier and no correction checkpoint");
  }
  alpha_ = config_.rcbc.alpha;
  policy_.setAlpha(alpha_);
  hooks_ = algorithm_->collectionHooks();
  collector_->checkHooks(hooks_);
  update_ = PpoUpdate(policy_.numParameters(), config_.ppo);
  if (config_.ppo.normalize_rewards)
    return_normalizer_ = std::make_unique<ReturnNormalizer>(numEnvs(), config_.ppo.gamma);
}

Trainer::~Trainer() = default;

void Trainer::startFromCheckpoint(const std::string& path) {
  if (!config_.rcbc.correction_checkpoint.empty())
    throw std::invalid_argument(
        "Trainer: start_checkpoint and rcbc.correction_checkpoint both start the network: set one");
  try {
    policy_.copyNetworkFrom(Policy::load(nn::Checkpoint::load(path)));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("Trainer: start checkpoint '" + path + "' does not fit env " + env_.name() +
                                " and this policy configuration: " + e.what());
  }
}

void Trainer::setAlpha(double alpha) {
  if (!std::isfinite(alpha) || alpha < 0.0) {
    throw std::invalid_argument("Trainer::setAlpha: alpha must be finite and >= 0, got " +
                                std::to_string(alpha));
  }
  alpha_ = alpha;
  policy_.setAlpha(alpha);
}
double Trainer::alpha() const { return alpha_; }
double Trainer::threshold() const { return rewardThreshold(config_.rcbc, alpha_); }
double Trainer::evaluationThreshold(double alpha) const {
  return algorithm_->constrainsReturn() ? rewardThreshold(config_.rcbc, alpha)
                                        : std::numeric_limits<double>::infinity();
}
int Trainer::numEnvs() const { return collector_->numEnvs(); }

const LagrangeMultiplier& Trainer::multiplier() const {
  const LagrangeMultiplier* table = algorithm_->multiplier();
  return table != nullptr ? *table : no_multiplier_;
}
double Trainer::lambdaAt(const Eigen::VectorXd& observation, int discrete_state) const {
  return algorithm_->lambdaAt(observation, discrete_state);
}
std::vector<double> Trainer::lambdaPerAlpha() const { return algorithm_->lambdaPerAlpha(); }

EvaluationResult Trainer::evaluate(envs::Env& env, int episodes, std::uint64_t seed, int max_steps,
                                   bool record_traces) {
  collector_->abandonEpisodes(&env);
  return evaluatePolicy(policy_, env, episodes, seed, max_steps, record_traces);
}

// collect -> algorithm (estimate episodes, reward relabelling) -> advantages -> algorithm
// (constraint, multiplier) -> PPO update.
IterationStats Trainer::iterate() {
  const PpoConfig& ppo = config_.ppo;
  IterationStats stats;
  stats.iteration = ++iteration_;
  stats.metric_names = env_.metricNames();
  stats.alpha = alpha_;
  const auto collect_start = Clock::now();
  Rollout& rollout = collector_->collect(policy_, alpha_, ppo.steps_per_iteration, hooks_);
  algorithm_->afterCollection(rollout, stats);
  stats.estimate_steps = rollout.estimate_steps;
  stats.estimate_return = rollout.estimate_return;
  stats.divergences = rollout.divergences;
  env_steps_ += ppo.steps_per_iteration + stats.estimate_steps;
  stats.env_steps = env_steps_;
  stats.metric_means = rollout.metric_sums;
  for (double& v : stats.metric_means) v /= ppo.steps_per_iteration;
  stats.episodes = static_cast<int>(rollout.episodes.size());
  stats.mean_episode_return = meanEpisodeReturn(rollout);
  stats.mean_episode_length = meanEpisodeLength(rollout);
  stats.collect_seconds = secondsSince(collect_start);

  const auto update_start = Clock::now();
  demonstrations_.refresh(policy_, alpha_);
  algorithm_->relabelRewards(rollout, stats);
  if (return_normalizer_) return_normalizer_->apply(rollout);
  rollout.buffer.computeAdvantages(ppo.gamma, ppo.gae_lambda);
  stats.threshold = threshold();
  stats.constraint = kNaN;
  algorithm_->beforeUpdate(rollout, stats);
  const UpdateSummary update = update_.run(policy_, rollout.buffer, batch_rng_, *algorithm_);
  stats.policy_loss = update.policy_loss;
  stats.value_loss = update.value_loss;
  stats.entropy = update.entropy;
  stats.approx_kl = update.approx_kl;
  stats.clip_fraction = update.clip_fraction;
  stats.bc_loss = update.with_bc ? update.bc_nll : kNaN;
  stats.bc_trimmed = update.with_bc ? update.bc_trimmed : 0.0;
  if (!update.with_bc && !demonstrations_.empty()) stats.bc_loss = demonstrations_.meanNll(policy_);
  stats.update_seconds = secondsSince(update_start);
  const double wall = stats.collect_seconds + stats.update_seconds;
  stats.steps_per_second =
      wall > 0 ? static_cast<double>(ppo.steps_per_iteration + stats.estimate_steps) / wall : 0.0;
  return stats;
}

void Trainer::save(const std::string& path, const std::map<std::string, std::string>& extra_metadata) const {
  nn::Checkpoint cp;
  policy_.save(cp, "policy/");
  algorithm_->save(cp);
  update_.save(cp);
  if (return_normalizer_) return_normalizer_->save(cp, "reward_normalizer/");
  collector_->save(cp, "collector/");
  saveRng(cp, "trainer/batch_rng", batch_rng_);
  cp.setMeta("algorithm", config_.algorithm);
  cp.setMeta("env", env_.name());
  cp.setMeta("alpha", alpha_);
  cp.setMeta("r_max", config_.rcbc.r_max);
  cp.setMeta("r_base", config_.rcbc.r_base);
  cp.setMeta("threshold", threshold());
  cp.setMeta("alpha_conditioned", policy_.config().alpha_conditioned ? "true" : "false");
  cp.setMeta("multiplier_kind", toString(config_.rcbc.multiplier));
  if (!config_.rcbc.alpha_samples.empty()) {
    // A corrected blend trains its middle only; its ends, alpha 0 and 1, are the composed policies
    // and drive too (policy_node accepts the listed range).
    std::vector<double> alphas = config_.rcbc.alpha_samples;
    if (policy_.actor().corrected()) {
      alphas.insert(alphas.end(), {0.0, 1.0});
      std::sort(alphas.begin(), alphas.end());
      alphas.erase(std::unique(alphas.begin(), alphas.end()), alphas.end());
    }
    std::string list;
    for (double a : alphas) list += (list.empty() ? "" : ",") + std::to_string(a);
    cp.setMeta("alpha_samples", list);
    cp.setMeta("alpha_sampling", config_.rcbc.alpha_uniform ? "uniform" : "list");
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
  const nn::Checkpoint cp = nn::Checkpoint::load(path);
  const Policy loaded = Policy::load(cp, "policy/");
  if (loaded.numParameters() != policy_.numParameters() ||
      !loaded.actionSpace().sameAs(policy_.actionSpace()) ||
      loaded.observationSize() != policy_.observationSize() || loaded.inputSize() != policy_.inputSize() ||
      loaded.config().alpha_blend != policy_.config().alpha_blend ||
      loaded.actor().correctionScale() != policy_.actor().correctionScale()) {
    const auto layout = [](const Policy& p) {
      return std::to_string(p.observationSize()) + " observations, " + std::to_string(p.inputSize()) +
             " inputs, " + std::to_string(p.actionSpace().size) + " actions, " +
             std::to_string(p.numParameters()) + " parameters" +
             (p.actor().corrected()    ? ", corrected alpha blend"
              : p.config().alpha_blend ? ", alpha blend"
                                       : "");
    };
    throw std::runtime_error("checkpoint '" + path + "': policy does not match this trainer (env " +
                             env_.name() + ": " + layout(policy_) + "; the checkpoint has " + layout(loaded) +
                             "); use a checkpoint trained on this env with the same policy settings "
                             "(hidden_sizes, alpha_conditioned, alpha_blend), or train without it");
  }
  policy_.parameters() = loaded.parameters();
  policy_.normalizer() = loaded.normalizer();
  algorithm_->load(cp);
  update_.load(cp);
  if (return_normalizer_) return_normalizer_->load(cp, "reward_normalizer/");
  collector_->load(cp, "collector/");
  if (cp.hasMeta("trainer/batch_rng")) loadRng(cp, "trainer/batch_rng", batch_rng_);
  setAlpha(cp.metaDouble("alpha"));
  iteration_ = static_cast<int>(cp.metaDouble("iteration"));
  env_steps_ = static_cast<long long>(cp.metaDouble("env_steps"));
}

}  // namespace rcbc::rl
