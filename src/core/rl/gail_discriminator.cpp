#include "rcbc/rl/gail_discriminator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/ppo_update.h"

namespace rcbc::rl {

namespace {
double softplus(double z) { return z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z)); }
double sigmoid(double z) {
  if (z >= 0) return 1.0 / (1.0 + std::exp(-z));
  const double e = std::exp(z);
  return e / (1.0 + e);
}
int actionFeatures(const Policy& p) { return p.discrete() ? p.actionSpace().size : p.actionSize(); }
}  // namespace

GailDiscriminator::GailDiscriminator(const GailConfig& config, const Policy& policy, std::uint64_t seed)
    : config_(config) {
  std::vector<int> sizes{policy.observationSize() + actionFeatures(policy)};
  sizes.insert(sizes.end(), config.hidden_sizes.begin(), config.hidden_sizes.end());
  sizes.push_back(1);
  net_ = nn::Mlp<float>(sizes, nn::Activation::Tanh);
  params_.resize(net_.numParameters());
  Rng init_rng(deriveSeed(seed, 5));
  net_.initialize(params_.data(), init_rng, std::sqrt(2.0), 1.0);
  nn::AdamConfig adam_config;
  adam_config.learning_rate = config.learning_rate;
  adam_ = nn::Adam<float>(net_.numParameters(), adam_config);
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
      const auto& z = net_.forward(params_.data(), minibatch_, cache_);
      d_logits_.resize(1, 2 * minibatch);
      double loss = 0.0;
      for (int k = 0; k < 2 * minibatch; ++k) {
        const double zk = z(0, k);
        const bool demo = k >= minibatch;  // label 1 for demonstrations
        loss += demo ? softplus(-zk) : softplus(zk);
        d_logits_(0, k) = static_cast<float>((sigmoid(zk) - (demo ? 1.0 : 0.0)) / minibatch);
      }
      loss_sum += loss / minibatch;
      ++loss_count;
      grad_.setZero(net_.numParameters());
      net_.backward(params_.data(), cache_, d_logits_, grad_.data());
      adam_.step(params_, grad_);
    }
  }
  return loss_count ? loss_sum / loss_count : std::numeric_limits<double>::quiet_NaN();
}

void GailDiscriminator::relabel(RolloutBuffer& buffer) {
  const auto& z = net_.forward(params_.data(), policy_features_, cache_);
  for (int t = 0; t < buffer.size; ++t) {
    buffer.rewards[t] = static_cast<float>(buffer.env_rewards[t] + config_.beta * softplus(z(0, t)));
  }
}

void GailDiscriminator::save(nn::Checkpoint& checkpoint) const {
  checkpoint.addTensor("discriminator/parameters", params_);
  checkpoint.addTensor("discriminator/adam/m", adam_.firstMoment());
  checkpoint.addTensor("discriminator/adam/v", adam_.secondMoment());
  checkpoint.addScalar("discriminator/adam/t", static_cast<double>(adam_.stepCount()));
}

void GailDiscriminator::load(const nn::Checkpoint& checkpoint) {
  const auto n = params_.size();
  if (checkpoint.hasTensor("discriminator/parameters"))
    params_ = checkpoint.tensor("discriminator/parameters", n, 1).matrix().cast<float>();
  if (checkpoint.hasTensor("discriminator/adam/m")) {
    adam_.setState(static_cast<long long>(checkpoint.scalar("discriminator/adam/t")),
                   checkpoint.tensor("discriminator/adam/m", n, 1).matrix().cast<float>(),
                   checkpoint.tensor("discriminator/adam/v", n, 1).matrix().cast<float>());
  }
}

}  // namespace rcbc::rl
