#pragma once
// RCBC's multiplier lambda(s) >= 0, updated once per iteration from a ConstraintReport before
// the policy update, then read per stored pair and per demonstrated pair for the update's
// weights. Kinds (rcbc.multiplier and rcbc.alpha_samples):
//  - GlobalMultiplier: one lambda (Eq. 6 as printed).
//  - TabularMultiplier: one lambda per discrete state; a state never visited keeps the initial value.
//  - NetworkMultiplier: lambda(s) = softplus(net(normalised s)), trained by its own Adam on
//    mean_i lambda(s_i) * C_i.
//  - AlphaBinnedMultiplier: alpha-conditioned training, one global or tabular lambda per
//    alpha_samples entry, each updated from the episodes run with (nearest) that alpha.
// Each saves and loads its whole state.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "rcbc/envs/env.h"
#include "rcbc/rl/actor_critic.h"
#include "rcbc/rl/constraint_estimator.h"
#include "rcbc/rl/demonstration_inputs.h"
#include "rcbc/rl/lagrange_multiplier.h"

namespace rcbc::nn {
class Checkpoint;
}

namespace rcbc::rl {

class Multiplier {
 public:
  virtual ~Multiplier() = default;
  virtual void update(const Rollout& rollout, const ConstraintReport& report) = 0;
  // This iteration's lambda of every stored pair.
  virtual void pairValues(const Rollout& rollout, Eigen::VectorXf& out) = 0;
  // Called once per iteration before demoValue() (network: evaluates the demonstrations;
  // tabular: resolves the discrete states of demonstrated observations visited so far).
  virtual void prepareDemonstrations(const DemonstrationInputs& /*demonstrations*/,
                                     const Rollout& /*rollout*/) {}
  // lambda of demonstrated pair j; alpha is the BC sample's alpha (read by the per-alpha kind only).
  virtual float demoValue(int j, double alpha) const = 0;
  // lambda(s): observation rows of a policy input (network), discrete state (tabular; < 0:
  // unknown), alpha (per-alpha kind: the nearest entry's).
  virtual double valueAt(const Eigen::Ref<const Eigen::MatrixXf>& observation_rows, int discrete_state,
                         double alpha) const = 0;
  // Per-alpha kind: each entry's lambda in list order (tabular: its table's mean); else empty.
  virtual std::vector<double> valuePerAlpha() const { return {}; }
  // The table behind the global, tabular and per-alpha kinds (null for the network).
  virtual const LagrangeMultiplier* lagrange() const { return nullptr; }
  virtual void save(nn::Checkpoint& checkpoint) const = 0;
  // Restores what a save() of the same kind and size wrote; sections missing in older files are kept.
  virtual void load(const nn::Checkpoint& checkpoint) = 0;
};

// The multiplier for an RCBC configuration (std::invalid_argument: a tabular lambda on an env
// without discrete states). seed: the run's seed (the network's initial weights).
std::unique_ptr<Multiplier> makeMultiplier(const RcbcConfig& config, const Policy& policy,
                                           const envs::Env& env, std::uint64_t seed);

}  // namespace rcbc::rl
