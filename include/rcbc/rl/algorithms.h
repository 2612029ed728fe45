#pragma once
// The built-in methods (paper section 3 and its baselines). The long discussion of each choice
// is in docs/design.md.
#include <memory>
#include <vector>

#include "rcbc/rl/algorithm.h"
#include "rcbc/rl/gail_discriminator.h"
#include "rcbc/rl/multiplier.h"

namespace rcbc::rl {

// Plain PPO (clipped surrogate, GAE).
class PpoAlgorithm : public Algorithm {
 public:
  using Algorithm::Algorithm;
};

// PPO with reward shaping: learning reward = env reward + TrainerConfig::reward_shaping(step).
class PpoRsAlgorithm : public Algorithm {
 public:
  explicit PpoRsAlgorithm(const AlgorithmContext& context);
  CollectionHooks collectionHooks() const override;
};

// PPO-based GAIL: learning reward = env reward + beta * -log(1 - D(s,a)), D retrained each iteration.
class PpoGailAlgorithm : public Algorithm {
 public:
  explicit PpoGailAlgorithm(const AlgorithmContext& context);
  void relabelRewards(Rollout& rollout, IterationStats& stats) override;
  void save(nn::Checkpoint& checkpoint) const override;
  void load(const nn::Checkpoint& checkpoint) override;

 private:
  GailDiscriminator discriminator_;
};

// Constrain2 (Eq. 8): maximise the PPO objective subject to mean BC NLL <= epsilon, with a
// multiplier mu (constraint epsilon - NLL) and the bounded re-weighting 1/(mu+1) PPO + mu/(mu+1) NLL.
class Constrain2Algorithm : public Algorithm {
 public:
  explicit Constrain2Algorithm(const AlgorithmContext& context);
  void beforeUpdate(const Rollout& rollout, IterationStats& stats) override;
  void actorWeights(const int* pairs, int count, Eigen::RowVectorXf& weights) const override;
  const BcBatch<float>* bcBatch(Rng& rng) override;
  const LagrangeMultiplier* multiplier() const override { return &mu_; }
  void save(nn::Checkpoint& checkpoint) const override;
  void load(const nn::Checkpoint& checkpoint) override;

 private:
  LagrangeMultiplier mu_;
  BcBatch<float> bc_;
};

// RCBC (Eq. 6, and Eq. 7 with rcbc.correction_checkpoint): lambda/(lambda+1) PPO on the env
// reward + 1/(lambda+1) BC NLL, lambda from its multiplier on C = E_hat[Q] - R_hat.
class RcbcAlgorithm : public Algorithm {
 public:
  explicit RcbcAlgorithm(const AlgorithmContext& context);
  CollectionHooks collectionHooks() const override;
  void afterCollection(Rollout& rollout, IterationStats& stats) override;
  void beforeUpdate(const Rollout& rollout, IterationStats& stats) override;
  void actorWeights(const int* pairs, int count, Eigen::RowVectorXf& weights) const override;
  const BcBatch<float>* bcBatch(Rng& rng) override;
  const SmoothnessBatch<float>* smoothnessBatch(Rng& rng) override;
  void weighSmoothnessRuns(SmoothnessBatch<float>& runs) const override;
  double lambdaAt(const Eigen::VectorXd& observation, int discrete_state) const override;
  std::vector<double> lambdaPerAlpha() const override { return multiplier_->valuePerAlpha(); }
  bool trainsAlphaConditioned() const override { return !config_.alpha_samples.empty(); }
  bool constrainsReturn() const override { return true; }
  const LagrangeMultiplier* multiplier() const override { return multiplier_->lagrange(); }
  void save(nn::Checkpoint& checkpoint) const override { multiplier_->save(checkpoint); }
  void load(const nn::Checkpoint& checkpoint) override { multiplier_->load(checkpoint); }

 private:
  void startFromCorrectionCheckpoint();
  double drawAlpha(Rng& rng) const;  // alpha-conditioned: an entry of the list, or uniform in its range
  const RcbcConfig& config_;
  std::unique_ptr<Policy> old_policy_;  // model correction: the frozen checkpoint
  ConstraintEstimator estimator_;
  std::unique_ptr<Multiplier> multiplier_;
  Eigen::VectorXf pair_lambda_;
  BcBatch<float> bc_;
  SmoothnessBatch<float> demo_runs_;  // rcbc.demo_smoothness
};

}  // namespace rcbc::rl
