#include "rcbc/rl/return_normalizer.h"

#include <algorithm>
#include <cmath>

#include "rcbc/nn/checkpoint.h"

namespace rcbc::rl {

ReturnNormalizer::ReturnNormalizer(int num_envs, double gamma)
    : gamma_(gamma), running_returns_(num_envs, 0.0) {}

void ReturnNormalizer::apply(Rollout& rollout) {
  RolloutBuffer& buffer = rollout.buffer;
  Eigen::Matrix<double, 1, 1> discounted;
  for (std::size_t env = 0; env < rollout.slices.size(); ++env) {
    double& running = running_returns_[env];
    for (int t = rollout.slices[env].first; t < rollout.slices[env].second; ++t) {
      running = running * gamma_ + buffer.rewards[t];
      discounted(0) = running;
      return_stats_.update(discounted);
      const double scale = 1.0 / std::sqrt(return_stats_.variance()[0] + 1e-8);
      buffer.rewards[t] = static_cast<float>(std::clamp(buffer.rewards[t] * scale, -10.0, 10.0));
      if (buffer.episodeEnds(t)) running = 0.0;
    }
  }
}

void ReturnNormalizer::save(nn::Checkpoint& checkpoint, const std::string& prefix) const {
  return_stats_.save(checkpoint, prefix + "stats/");
  checkpoint.addTensor(prefix + "running_returns",
                       Eigen::Map<const Eigen::VectorXd>(running_returns_.data(), running_returns_.size()));
}

void ReturnNormalizer::load(const nn::Checkpoint& checkpoint, const std::string& prefix) {
  if (!checkpoint.hasTensor(prefix + "running_returns")) return;  // written before it was saved
  return_stats_ = nn::RunningNormalizer::load(checkpoint, prefix + "stats/");
  running_returns_ =
      checkpoint.tensor(prefix + "running_returns", static_cast<long>(running_returns_.size()), 1).data;
}

}  // namespace rcbc::rl
