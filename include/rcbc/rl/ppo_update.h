#pragma once
// The PPO update: `epochs` passes over the rollout in shuffled minibatches, each a clipped
// surrogate + value + entropy loss, optionally weighted per pair and joined by a BC minibatch
// (what the algorithm adds, through UpdateTerms), then one Adam step on the flat parameter vector
// after clipping the gradient norm.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "rcbc/common/random.h"
#include "rcbc/nn/adam.h"
#include "rcbc/rl/actor_critic.h"
#include "rcbc/rl/rollout_buffer.h"

namespace rcbc::nn {
class Checkpoint;
}

namespace rcbc::rl {

struct PpoConfig;

// What an algorithm adds to each PPO minibatch.
class UpdateTerms {
 public:
  virtual ~UpdateTerms() = default;
  // Weights of the surrogate term for the minibatch's pairs (buffer indices); empty: 1 each.
  virtual void actorWeights(const int* /*pairs*/, int /*count*/, Eigen::RowVectorXf& weights) const {
    weights.resize(0);
  }
  // A BC minibatch to add (drawn with the update's rng), or null.
  virtual const BcBatch<float>* bcBatch(Rng& /*rng*/) { return nullptr; }
  // A further smoothness batch whose term is added to the gradient (drawn with the update's rng),
  // or null.
  virtual const SmoothnessBatch<float>* smoothnessBatch(Rng& /*rng*/) { return nullptr; }
  // Sets the run weights of the minibatch's own smoothness runs (ppo.action_smoothness); default
  // none.
  virtual void weighSmoothnessRuns(SmoothnessBatch<float>& /*runs*/) const {}
};

struct UpdateSummary {  // means over the minibatches
  double policy_loss = 0.0, value_loss = 0.0, entropy = 0.0, approx_kl = 0.0, clip_fraction = 0.0;
  bool with_bc = false;  // a BC minibatch joined every update
  double bc_nll = 0.0, bc_trimmed = 0.0;
  double action_change = 0.0;  // with action_smoothness: mean |difference of mu|_1 (SmoothnessBatch)
};

class PpoUpdate {
 public:
  PpoUpdate() = default;
  PpoUpdate(int num_parameters, const PpoConfig& config);
  UpdateSummary run(Policy& policy, const RolloutBuffer& buffer, Rng& rng, UpdateTerms& terms);
  // The minibatch's steps (buffer indices) whose next `order` stored steps are of the same
  // episode and env, each with those steps.
  static void gatherSmoothnessRuns(const RolloutBuffer& buffer, const int* starts, int count, int order,
                                   SmoothnessBatch<float>& out);
  // Adam's state ("adam/m", "adam/v", "adam/t"); load() keeps it when the file has none.
  void save(nn::Checkpoint& checkpoint) const;
  void load(const nn::Checkpoint& checkpoint);

 private:
  // CAPS's spatial term on the minibatch's inputs, added to grad_.
  void addSpatialSmoothness(const Policy& policy, const Eigen::MatrixXf& inputs, Rng& rng);
  double clip_range_ = 0.2, value_coef_ = 0.5, entropy_coef_ = 0.0, max_grad_norm_ = 0.5;
  int minibatch_size_ = 64, epochs_ = 10;
  bool normalize_advantages_ = true;
  double action_smoothness_ = 0.0;
  int action_smoothness_order_ = 1;
  double spatial_smoothness_ = 0.0, spatial_noise_ = 0.05;
  SmoothnessBatch<float> spatial_;
  nn::Adam<float> adam_;
  Eigen::VectorXf grad_;
  PpoBatch<float> batch_;
  SmoothnessBatch<float> smoothness_;
  std::vector<int> order_;
};

// ppo.smoothness_weights as SmoothnessBatch::weights (empty: 1 each).
Eigen::VectorXf smoothnessWeights(const PpoConfig& config);

// Fisher-Yates with uniformIndex (the order every update of the run draws).
void shuffle(std::vector<int>& values, Rng& rng);

}  // namespace rcbc::rl
