#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/nn/distributions.h"
#include "rcbc/rl/algorithms.h"

namespace rcbc::rl {

RcbcAlgorithm::RcbcAlgorithm(const AlgorithmContext& context)
    : Algorithm(context), config_(context.config.rcbc) {
  if (context.config.ppo.normalize_rewards &&
      (config_.estimate == ConstraintEstimate::CriticQ || !config_.correction_checkpoint.empty())) {
    throw std::invalid_argument(
        "Trainer: ppo.normalize_rewards rescales the critic; it cannot be combined with rcbc.estimate "
        "critic_q or "
        "rcbc.correction_checkpoint");
  }
  if (config_.estimate == ConstraintEstimate::DeterministicReturn &&
      (config_.multiplier != MultiplierKind::Global || !config_.correction_checkpoint.empty())) {
    throw std::invalid_argument(
        "Trainer: rcbc.estimate deterministic_return gives one estimate per alpha: it needs rcbc.multiplier "
        "global and no rcbc.correction_checkpoint");
  }
  if (!config_.correction_checkpoint.empty()) startFromCorrectionCheckpoint();
  if (!config_.alpha_samples.empty()) {
    if (!context.policy.config().alpha_conditioned || config_.multiplier == MultiplierKind::Network ||
        old_policy_) {
      throw std::invalid_argument(
          "Trainer: rcbc.alpha_samples needs algorithm rcbc, policy.alpha_conditioned, the global or tabular "
          "multiplier and no correction checkpoint");
    }
    for (double a : config_.alpha_samples) {
      if (!std::isfinite(a) || a < 0.0)
        throw std::invalid_argument("Trainer: alpha_samples must be finite and >= 0");
    }
  }
  if (config_.smoothness_scale_at_alpha_1 != 1.0 && config_.alpha_samples.empty()) {
    throw std::invalid_argument(
        "Trainer: rcbc.smoothness_scale_at_alpha_1 weighs the smoothness terms by each run's alpha: it needs "
        "rcbc.alpha_samples (set it to 1 to train without them)");
  }
  estimator_ = makeConstraintEstimator(config_, old_policy_ != nullptr);
  multiplier_ = makeMultiplier(config_, context.policy, context.env, context.config.seed);
  if (config_.demo_smoothness > 0.0) {
    if (context.policy.discrete() || context.demonstrations.empty())
      throw std::invalid_argument("Trainer: rcbc.demo_smoothness needs Box actions and demonstrations");
    const PpoConfig& ppo = context.config.ppo;
    demo_runs_.order = ppo.action_smoothness_order;
    demo_runs_.coef = config_.demo_smoothness;
    demo_runs_.weights = smoothnessWeights(ppo);
  }
  bc_.trim = config_.bc_trim;
  bc_.min_log_std =
      config_.bc_min_std > 0.0 ? std::log(config_.bc_min_std) : -std::numeric_limits<double>::infinity();
}

// Eq. 7: policy and critic start from the checkpoint; a frozen copy gives Q_old.
void RcbcAlgorithm::startFromCorrectionCheckpoint() {
  const std::string& path = config_.correction_checkpoint;
  const nn::Checkpoint checkpoint = nn::Checkpoint::load(path);
  const Policy loaded = Policy::load(checkpoint);
  const envs::Space obs_space = context_.env.observationSpace();
  const envs::Space act_space = context_.env.actionSpace();
  if (!loaded.actionSpace().sameAs(act_space) || loaded.observationSize() != obs_space.size) {
    throw std::invalid_argument("Trainer: correction checkpoint '" + path +
                                "' was trained for other observation/action spaces than env " +
                                context_.env.name());
  }
  Rng init_rng(deriveSeed(context_.config.seed, 3));
  Policy& policy = context_.policy;
  policy = Policy(obs_space, act_space, loaded.config(), init_rng);  // the env's own observation space
  policy.parameters() = loaded.parameters();
  policy.normalizer() = loaded.normalizer();
  context_.config.policy = policy.config();
  old_policy_ = std::make_unique<Policy>(policy);
}

double RcbcAlgorithm::drawAlpha(Rng& rng) const {
  const std::vector<double>& list = config_.alpha_samples;
  if (!config_.alpha_uniform) return list[uniformIndex(rng, static_cast<int>(list.size()))];
  const auto [lo, hi] = std::minmax_element(list.begin(), list.end());
  return *lo + (*hi - *lo) * nn::uniform01(rng);
}

CollectionHooks RcbcAlgorithm::collectionHooks() const {
  CollectionHooks hooks;
  if (!config_.alpha_samples.empty()) hooks.draw_alpha = [this](Rng& rng) { return drawAlpha(rng); };
  hooks.old_policy = old_policy_.get();
  hooks.old_value_at_start =
      old_policy_ != nullptr && config_.estimate == ConstraintEstimate::DiscountedEpisodeReturn;
  hooks.record_observation_states = config_.multiplier == MultiplierKind::Tabular;
  return hooks;
}

// Deterministic estimate: the policy that collected the iteration, mean action, on the training
// env; every step counts towards the iteration.
void RcbcAlgorithm::afterCollection(Rollout& rollout, IterationStats& stats) {
  if (config_.estimate != ConstraintEstimate::DeterministicReturn ||
      stats.iteration % config_.estimate_every != 0)
    return;
  const std::uint64_t seed = deriveSeed(deriveSeed(context_.config.seed, 8), stats.iteration);
  // Every estimate's steps count towards the iteration.
  auto evaluate = [&]() {
    EvaluationResult result = context_.evaluateOnTrainingEnv(config_.estimate_episodes, seed,
                                                             context_.config.ppo.max_episode_steps);
    for (int length : result.lengths) rollout.estimate_steps += length;
    rollout.divergences += result.divergences;
    return result;
  };
  if (config_.alpha_samples.empty()) {
    rollout.estimate_return = evaluate().meanReturn();
    return;
  }
  // One estimate per alpha (each alpha's lambda against its own threshold); the mean is reported.
  double sum = 0.0;
  for (const EvaluationResult& r : evaluateAtAlphas(context_.policy, config_.alpha_samples, evaluate)) {
    rollout.estimate_alpha_returns.push_back(r.meanReturn());
    sum += rollout.estimate_alpha_returns.back();
  }
  rollout.estimate_return = sum / static_cast<double>(config_.alpha_samples.size());
}

// The multiplier moves once per iteration, before the policy update, so the update already uses it.
void RcbcAlgorithm::beforeUpdate(const Rollout& rollout, IterationStats& stats) {
  const ConstraintReport report = estimator_(rollout, stats.alpha);
  stats.threshold = report.threshold;
  stats.constraint = report.constraint;
  multiplier_->update(rollout, report);
  multiplier_->pairValues(rollout, pair_lambda_);
  multiplier_->prepareDemonstrations(context_.demonstrations, rollout);
  stats.lambda = static_cast<double>(pair_lambda_.mean());
}

void RcbcAlgorithm::actorWeights(const int* pairs, int count, Eigen::RowVectorXf& weights) const {
  weights.resize(count);
  for (int k = 0; k < count; ++k) {
    const float lambda = pair_lambda_[pairs[k]];
    weights[k] = lambda / (lambda + 1.0f);
  }
}

const BcBatch<float>* RcbcAlgorithm::bcBatch(Rng& rng) {
  const Policy& policy = context_.policy;
  const double smoothing = policy.discrete() ? config_.bc_label_smoothing : 0.0;
  const bool sampling = !config_.alpha_samples.empty();
  const int alpha_row = policy.observationSize();
  context_.demonstrations.sample(config_.bc_minibatch_size, rng, bc_, [&](int k, int j) {
    if (smoothing > 0.0 && nn::uniform01(rng) < smoothing)
      bc_.actions(0, k) = static_cast<float>(uniformIndex(rng, policy.actionSpace().size));
    double alpha = policy.alpha();
    if (sampling) {  // each BC sample gets a random alpha and that alpha's lambda
      alpha = drawAlpha(rng);
      bc_.inputs(alpha_row, k) = static_cast<float>(alpha);
    }
    const float lambda = multiplier_->demoValue(j, alpha);
    return 1.0f / (lambda + 1.0f);
  });
  return &bc_;
}

const SmoothnessBatch<float>* RcbcAlgorithm::smoothnessBatch(Rng& rng) {
  if (config_.demo_smoothness <= 0.0) return nullptr;
  context_.demonstrations.sampleRuns(config_.bc_minibatch_size, demo_runs_.order, rng, demo_runs_);
  if (!config_.alpha_samples.empty()) {  // each run at one random alpha, as the BC samples
    const int alpha_row = context_.policy.observationSize();
    for (int k = 0; k < demo_runs_.size(); ++k) {
      const float alpha = static_cast<float>(drawAlpha(rng));
      for (int i = 0; i <= demo_runs_.order; ++i) demo_runs_.steps[i](alpha_row, k) = alpha;
    }
    weighSmoothnessRuns(demo_runs_);
  }
  return &demo_runs_;
}

void RcbcAlgorithm::weighSmoothnessRuns(SmoothnessBatch<float>& runs) const {
  // A scale other than 1 implies alpha_samples (the constructor refuses it otherwise); the runs
  // come unweighted from their gathering.
  if (config_.smoothness_scale_at_alpha_1 == 1.0) return;
  const int alpha_row = context_.policy.observationSize();
  const auto scale = static_cast<float>(config_.smoothness_scale_at_alpha_1);
  runs.run_weights.resize(runs.size());
  for (int k = 0; k < runs.size(); ++k) {
    const float alpha = runs.steps[0](alpha_row, k);
    runs.run_weights[k] =
        config_.smoothness_scale_geometric ? std::pow(scale, alpha) : 1.0f + alpha * (scale - 1.0f);
  }
}

double RcbcAlgorithm::lambdaAt(const Eigen::VectorXd& observation, int discrete_state) const {
  // The same input as in training: the policy's (optionally normalised) observation rows.
  Eigen::MatrixXf input;
  context_.policy.makeInputs(observation, input);
  return multiplier_->valueAt(input.topRows(context_.policy.observationSize()), discrete_state,
                              context_.policy.alpha());
}

}  // namespace rcbc::rl
