#pragma once
// One trainer for PPO and everything built on it (PPO+RS, PPO+GAIL, RCBC of paper Eq. 6/7,
// Constrain2 of Eq. 8), as a loop over parts: RolloutCollector -> Algorithm (its constraint
// estimator and multiplier) -> PpoUpdate. iterate() collects ppo.steps_per_iteration env steps
// with the current policy, lets the algorithm act on the rollout, runs the update and returns the
// iteration's stats. Seeded: the same config (seed included) and env(s) give a bit-identical run,
// and save() + load() resume it exactly (see save()). docs/design.md tells how the parts fit and
// why each RCBC choice was made where the paper is silent.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rcbc/common/random.h"
#include "rcbc/data/demonstration_dataset.h"
#include "rcbc/envs/env.h"
#include "rcbc/rl/actor_critic.h"
#include "rcbc/rl/demonstration_inputs.h"
#include "rcbc/rl/evaluation.h"
#include "rcbc/rl/lagrange_multiplier.h"
#include "rcbc/rl/ppo_update.h"
#include "rcbc/rl/rollout_collector.h"
#include "rcbc/rl/trainer_config.h"

namespace rcbc::rl {

class Algorithm;
class ReturnNormalizer;

class Trainer {
 public:
  // demonstrations: required by the methods that train from them (needsDemonstrations();
  // std::invalid_argument otherwise, also when its sizes do not match the env); must outlive the
  // trainer. The env must outlive it too.
  Trainer(envs::Env& env, const TrainerConfig& config,
          const data::DemonstrationDataset* demonstrations = nullptr);
  // Parallel collection from envs.size() envs, one thread each (see RolloutCollector), plus the
  // slots of `remote` (rollout workers elsewhere; must outlive the trainer). Env 0 is the
  // "training env" (deterministic estimate, checkpoint metadata).
  Trainer(const std::vector<envs::Env*>& envs, const TrainerConfig& config,
          const data::DemonstrationDataset* demonstrations = nullptr, RemoteSlices* remote = nullptr);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  IterationStats iterate();

  // Deterministic evaluation with the current policy. If env is the training env, the
  // in-progress training episode is abandoned (the next iterate() starts a new one).
  EvaluationResult evaluate(envs::Env& env, int episodes, std::uint64_t seed, int max_steps = 0,
                            bool record_traces = false);

  // Effective from the next update (trainer_node's set_alpha calls this between iterations).
  void setAlpha(double alpha);
  double alpha() const;
  double threshold() const;  // rewardThreshold(rcbc, alpha)
  // What checkpoint selection counts a return at `alpha` up to: R_hat for a method with a reward
  // threshold (RCBC), +inf for the others (checkpoint_selection.h).
  double evaluationThreshold(double alpha) const;
  envs::Env& env() { return env_; }  // env 0, the training env

  const TrainerConfig& config() const { return config_; }
  Policy& policy() { return policy_; }
  const Policy& policy() const { return policy_; }
  // Global or tabular multiplier (RCBC; alpha-conditioned training: one entry, or one table, per
  // alpha_samples value), or mu (Constrain2); for other methods an unused one at rcbc.lagrange.initial.
  const LagrangeMultiplier& multiplier() const;
  // lambda(s) for any kind: global value, table entry of discrete_state, or the network at obs
  // (alpha-conditioned training: the entry of the alpha_samples value nearest to alpha()).
  double lambdaAt(const Eigen::VectorXd& observation, int discrete_state) const;
  // Alpha-conditioned training: each alpha_samples entry's lambda, in list order (tabular: the
  // mean over that entry's table). Empty for a fixed-alpha run or a lambda network.
  std::vector<double> lambdaPerAlpha() const;
  int iteration() const { return iteration_; }
  int numEnvs() const;  // local envs plus remote slots
  // Remote slices the local envs collected because they did not arrive in time.
  long long slicesCollectedLocally() const { return collector_->slicesCollectedLocally(); }
  long long envSteps() const { return env_steps_; }

  // Whole learner state: policy + critic + normaliser, the algorithm's sections (multipliers,
  // lambda network, discriminator, each with its Adam state), the update's Adam, the reward
  // normaliser, every random stream and counter; metadata: algorithm, env name, spaces, alpha,
  // r_max, alpha_conditioned, seed, plus extra. An env's episode in progress is not saved: a run
  // saved between episodes resumes exactly; otherwise each env starts a new episode.
  void save(const std::string& path, const std::map<std::string, std::string>& extra_metadata = {}) const;
  // Restores a save() of a trainer with the same env spaces and network sizes
  // (std::runtime_error naming the file otherwise).
  void load(const std::string& path);

 private:
  void startFromCheckpoint(const std::string& path);  // config_.start_checkpoint
  envs::Env& env_;
  TrainerConfig config_;
  Policy policy_;
  DemonstrationInputs demonstrations_;
  Rng batch_rng_;  // minibatch order, BC draws, GAIL minibatches
  double alpha_ = 0.8;
  std::unique_ptr<RolloutCollector> collector_;
  std::unique_ptr<Algorithm> algorithm_;
  CollectionHooks hooks_;
  PpoUpdate update_;
  std::unique_ptr<ReturnNormalizer> return_normalizer_;  // ppo.normalize_rewards
  LagrangeMultiplier no_multiplier_;
  int iteration_ = 0;
  long long env_steps_ = 0;
};

}  // namespace rcbc::rl
