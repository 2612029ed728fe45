#include "rcbc/rl/gail_discriminator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/nn/logistic.h"
#include "rcbc/rl/ppo_update.h"

namespace rcbc::rl {

namespace {
int actionFeatures(const Policy& p) { return p.discrete() ? p.actionSpace().size : p.actionSize(); }
}  // namespace

GailDiscriminator::GailDiscriminator(const GailConfig& config, const Policy& policy, std::uint64_t seed)
    : config_(config) {
  std::vector<int> sizes{policy.observationSize() + actionFeatures(policy)};
  sizes.insert(sizes.end(), config.hidden_sizes.begin(), config.hidden_sizes.end());
  sizes.push_back(1);
  Rng init_rng(deriveSeed(seed, 5));
  net_ = nn::TrainableMlp(sizes, init_rng, 1.0, config.learning_rate);
}

void GailDiscriminator::features(const Policy& p, const Eigen::Ref<const Eigen::MatrixXf>& inputs,
                                 const Eigen::Ref<const Eigen::MatrixXf>& actions,
                                 Eigen::MatrixXf& out) const {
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

double GailDiscriminator::train(const Policy& policy, const RolloutBuffer& buffer,
                                const DemonstrationInputs& demonstrations, Rng& rng) {
  const int steps = buffer.size;
  features(policy, buffer.inputs.leftCols(steps), buffer.actions.leftCols(steps), policy_features_);
  features(policy, demonstrations.inputs(), demonstrations.actions(), demo_features_);
  const int minibatch = std::min(config_.minibatch_size, steps);
  order_.resize(steps);
  double loss_sum = 0.0;
  int loss_count = 0;
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    for (int i = 0; i < steps; ++i) order_[i] = i;
    shuffle(order_, rng);
    for (int start = 0; start + minibatch <= steps; start += minibatch) {
      minibatch_.resize(policy_features_.rows(), 2 * minibatch);
      for (int k = 0; k < minibatch; ++k) {
        minibatch_.col(k) = policy_features_.col(order_[start + k]);
        minibatch_.col(minibatch + k) = demo_features_.col(uniformIndex(rng, demonstrations.size()));
      }
      const auto& z = net_.forward(minibatch_);
      d_logits_.resize(1, 2 * minibatch);
      double loss = 0.0;
      for (int k = 0; k < 2 * minibatch; ++k) {
        const double zk = z(0, k);
        const bool demo = k >= minibatch;  // label 1 for demonstrations
        loss += demo ? nn::softplus(-zk) : nn::softplus(zk);
        d_logits_(0, k) = static_cast<float>((nn::sigmoid(zk) - (demo ? 1.0 : 0.0)) / minibatch);
      }
      loss_sum += loss / minibatch;
      ++loss_count;
      net_.step(d_logits_);
    }
  }
  return loss_count ? loss_sum / loss_count : std::numeric_limits<double>::quiet_NaN();
}

void GailDiscriminator::relabel(RolloutBuffer& buffer) {
  const auto& z = net_.forward(policy_features_);
  for (int t = 0; t < buffer.size; ++t) {
    buffer.rewards[t] = static_cast<float>(buffer.env_rewards[t] + config_.beta * nn::softplus(z(0, t)));
  }
}

void GailDiscriminator::save(nn::Checkpoint& checkpoint) const { net_.save(checkpoint, "discriminator/"); }
void GailDiscriminator::load(const nn::Checkpoint& checkpoint) { net_.load(checkpoint, "discriminator/"); }

}  // namespace rcbc::rl
