#pragma once
// One class per training method over the same loop (Trainer: collect -> algorithm -> PPO update).
// An algorithm says what it asks of the collection, what it does to the rollout before the
// advantages (extra estimate episodes, relabelled rewards), what it does before the update (its
// constraint and multiplier), and what it adds to each minibatch (UpdateTerms: weights, a BC batch).
// A new method is one subclass and one AlgorithmRegistry entry (docs/design.md shows one).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rcbc/rl/constraint_estimator.h"
#include "rcbc/rl/demonstration_inputs.h"
#include "rcbc/rl/evaluation.h"
#include "rcbc/rl/lagrange_multiplier.h"
#include "rcbc/rl/ppo_update.h"
#include "rcbc/rl/rollout_collector.h"
#include "rcbc/rl/trainer_config.h"

namespace rcbc::nn {
class Checkpoint;
}

namespace rcbc::rl {

// What the trainer lends an algorithm; all of it outlives the algorithm.
struct AlgorithmContext {
  TrainerConfig& config;  // the trainer's copy (model correction completes config.policy)
  Policy& policy;
  const envs::Env& env;  // env 0 (spaces, discrete states)
  const DemonstrationInputs& demonstrations;
  Rng* batch_rng;  // the update's stream (minibatch order, BC draws; GAIL's minibatches first)
  // Deterministic episodes on the training env; its episode in progress is abandoned.
  std::function<EvaluationResult(int episodes, std::uint64_t seed, int max_steps)> evaluateOnTrainingEnv;
};

class Algorithm : public UpdateTerms {
 public:
  explicit Algorithm(const AlgorithmContext& context);
  ~Algorithm() override;

  virtual CollectionHooks collectionHooks() const { return {}; }
  // After the collection: more env work that counts towards the iteration (RCBC's deterministic
  // estimate: fills rollout.estimate_steps / estimate_return).
  virtual void afterCollection(Rollout& /*rollout*/, IterationStats& /*stats*/) {}
  // Before the advantages: the learning reward (GAIL's discriminator bonus).
  virtual void relabelRewards(Rollout& /*rollout*/, IterationStats& /*stats*/) {}
  // After the advantages, before the update: constraint and multiplier. The default reports the
  // reward constraint of rcbc.alpha / rcbc.r_max, so baselines can be compared on it.
  virtual void beforeUpdate(const Rollout& rollout, IterationStats& stats);

  // RCBC's lambda(s) at a raw observation (0 for methods without one).
  virtual double lambdaAt(const Eigen::VectorXd& /*observation*/, int /*discrete_state*/) const {
    return 0.0;
  }
  virtual std::vector<double> lambdaPerAlpha() const { return {}; }
  // Trains one alpha-conditioned policy over rcbc.alpha_samples (the trainer refuses the list otherwise).
  virtual bool trainsAlphaConditioned() const { return false; }
  // Whether the method asks for a return of at least R_hat (RCBC) rather than the most return.
  virtual bool constrainsReturn() const { return false; }
  // The multiplier table (RCBC's lambda, Constrain2's mu), or null.
  virtual const LagrangeMultiplier* multiplier() const { return nullptr; }
  // The algorithm's own checkpoint sections.
  virtual void save(nn::Checkpoint& /*checkpoint*/) const {}
  virtual void load(const nn::Checkpoint& /*checkpoint*/) {}

 protected:
  AlgorithmContext context_;
  ConstraintEstimator reporting_estimator_;
};

struct AlgorithmEntry {
  std::string name;
  bool needs_demonstrations = false;
  std::function<std::unique_ptr<Algorithm>(const AlgorithmContext&)> make;
};

// The methods TrainerConfig::algorithm names: the built-ins (ppo, ppo_rs, ppo_gail, rcbc,
// constrain2) and any added with add().
class AlgorithmRegistry {
 public:
  static AlgorithmRegistry& instance();
  void add(AlgorithmEntry entry);  // std::invalid_argument if the name is taken
  // std::invalid_argument "unknown algorithm 'x' (choose ppo, ...)" otherwise.
  const AlgorithmEntry& find(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  AlgorithmRegistry();
  std::vector<AlgorithmEntry> entries_;
};

// The one home of "this method trains from demonstrations".
bool needsDemonstrations(const std::string& algorithm);

}  // namespace rcbc::rl
