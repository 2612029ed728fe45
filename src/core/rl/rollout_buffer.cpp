#include "rcbc/rl/rollout_buffer.h"

#include <stdexcept>
#include <string>

namespace rcbc::rl {

void RolloutBuffer::reset(int input_size, int action_size, int capacity) {
  if (input_size <= 0 || action_size <= 0 || capacity <= 0) {
    throw std::invalid_argument("RolloutBuffer::reset: sizes must be positive");
  }
  inputs.resize(input_size, capacity);
  actions.resize(action_size, capacity);
  for (Row* r : {&log_probs, &values, &rewards, &env_rewards, &next_values, &advantages, &returns})
    r->resize(capacity);
  terminated.assign(capacity, 0);
  truncated.assign(capacity, 0);
  cut.assign(capacity, 0);
  discrete_states.assign(capacity, -1);
  episode_ids.assign(capacity, 0);
  size = 0;
}

void RolloutBuffer::computeAdvantages(double gamma, double gae_lambda) {
  std::vector<std::uint8_t> ends(size);
  for (int t = 0; t < size; ++t) ends[t] = episodeEnds(t) || cut[t] ? 1 : 0;
  Row adv, ret;
  computeGae(rewards.head(size), values.head(size), next_values.head(size), ends, gamma, gae_lambda, adv,
             ret);
  advantages.head(size) = adv;
  returns.head(size) = ret;
}

void computeGae(const Eigen::Ref<const Eigen::RowVectorXf>& rewards,
                const Eigen::Ref<const Eigen::RowVectorXf>& values,
                const Eigen::Ref<const Eigen::RowVectorXf>& next_values,
                const std::vector<std::uint8_t>& episode_ends, double gamma, double gae_lambda,
                Eigen::RowVectorXf& advantages, Eigen::RowVectorXf& returns) {
  const Eigen::Index n = rewards.size();
  if (values.size() != n || next_values.size() != n || static_cast<Eigen::Index>(episode_ends.size()) != n) {
    throw std::invalid_argument(
        "computeGae: rewards, values, next_values and episode_ends differ in length (" + std::to_string(n) +
        ", " + std::to_string(values.size()) + ", " + std::to_string(next_values.size()) + ", " +
        std::to_string(episode_ends.size()) + ")");
  }
  advantages.resize(n);
  returns.resize(n);
  double next_advantage = 0.0;
  for (Eigen::Index t = n - 1; t >= 0; --t) {
    const double delta = rewards[t] + gamma * next_values[t] - values[t];
    const double carry = episode_ends[t] ? 0.0 : gamma * gae_lambda * next_advantage;
    const double a = delta + carry;
    advantages[t] = static_cast<float>(a);
    returns[t] = static_cast<float>(a + values[t]);
    next_advantage = a;
  }
}

}  // namespace rcbc::rl
