#pragma once
// GAIL's discriminator D(s,a) = sigmoid(net(normalised s, action features)): an MLP trained each
// iteration by Adam on the logistic loss, demonstrated pairs labelled 1, the rollout's 0.
// Action features: the action clipped to the Box, or one-hot for Discrete.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "rcbc/nn/trainable_mlp.h"
#include "rcbc/rl/demonstration_inputs.h"
#include "rcbc/rl/rollout_buffer.h"
#include "rcbc/rl/trainer_config.h"

namespace rcbc::nn {
class Checkpoint;
}

namespace rcbc::rl {

class GailDiscriminator {
 public:
  GailDiscriminator(const GailConfig& config, const Policy& policy, std::uint64_t seed);
  // config.epochs passes over the buffer's pairs in minibatches, each against as many
  // demonstrated pairs drawn with rng; returns the mean loss (NaN if no minibatch ran).
  double train(const Policy& policy, const RolloutBuffer& buffer, const DemonstrationInputs& demonstrations,
               Rng& rng);
  // rewards = env_rewards + beta * -log(1 - D(s,a)) for the pairs of the last train().
  void relabel(RolloutBuffer& buffer);
  // "discriminator/parameters" and "discriminator/adam/{m,v,t}".
  void save(nn::Checkpoint& checkpoint) const;
  void load(const nn::Checkpoint& checkpoint);

 private:
  void features(const Policy& policy, const Eigen::Ref<const Eigen::MatrixXf>& inputs,
                const Eigen::Ref<const Eigen::MatrixXf>& actions, Eigen::MatrixXf& out) const;
  GailConfig config_;
  nn::TrainableMlp net_;
  Eigen::MatrixXf policy_features_, demo_features_, minibatch_, d_logits_;
  std::vector<int> order_;
};

}  // namespace rcbc::rl
