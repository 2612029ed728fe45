// The paper's baselines: PPO+RS, PPO+GAIL and Constrain2 (plain PPO is the base class alone).
#include <cmath>
#include <stdexcept>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/algorithms.h"

namespace rcbc::rl {

PpoRsAlgorithm::PpoRsAlgorithm(const AlgorithmContext& context) : Algorithm(context) {
  if (!context.config.reward_shaping)
    throw std::invalid_argument("Trainer: ppo_rs needs TrainerConfig::reward_shaping");
}

CollectionHooks PpoRsAlgorithm::collectionHooks() const {
  CollectionHooks hooks;
  hooks.reward_bonus = context_.config.reward_shaping;
  return hooks;
}

PpoGailAlgorithm::PpoGailAlgorithm(const AlgorithmContext& context)
    : Algorithm(context), discriminator_(context.config.gail, context.policy, context.config.seed) {}

void PpoGailAlgorithm::relabelRewards(Rollout& rollout, IterationStats& stats) {
  stats.discriminator_loss =
      discriminator_.train(context_.policy, rollout.buffer, context_.demonstrations, *context_.batch_rng);
  discriminator_.relabel(rollout.buffer);
}

void PpoGailAlgorithm::save(nn::Checkpoint& checkpoint) const { discriminator_.save(checkpoint); }
void PpoGailAlgorithm::load(const nn::Checkpoint& checkpoint) { discriminator_.load(checkpoint); }

Constrain2Algorithm::Constrain2Algorithm(const AlgorithmContext& context)
    : Algorithm(context), mu_(1, context.config.constrain2.multiplier) {}

void Constrain2Algorithm::beforeUpdate(const Rollout& rollout, IterationStats& stats) {
  Algorithm::beforeUpdate(rollout, stats);
  const double nll = context_.demonstrations.meanNll(context_.policy);
  mu_.update(context_.config.constrain2.epsilon - nll);
  stats.mu = mu_.value();
}

void Constrain2Algorithm::actorWeights(const int*, int count, Eigen::RowVectorXf& weights) const {
  const float mu = static_cast<float>(mu_.value());
  weights.setConstant(count, 1.0f / (mu + 1.0f));
}

const BcBatch<float>* Constrain2Algorithm::bcBatch(Rng& rng) {
  const float mu = static_cast<float>(mu_.value());
  context_.demonstrations.sample(context_.config.constrain2.bc_minibatch_size, rng, bc_,
                                 [mu](int, int) { return mu / (mu + 1.0f); });
  return &bc_;
}

void Constrain2Algorithm::save(nn::Checkpoint& checkpoint) const { mu_.save(checkpoint, "multiplier/"); }
void Constrain2Algorithm::load(const nn::Checkpoint& checkpoint) {
  mu_.loadIfSameSize(checkpoint, "multiplier/");
}

}  // namespace rcbc::rl
