#pragma once
// On-policy rollout storage and generalised advantage estimation.
// Terminated and truncated steps are kept apart: a terminated step bootstraps from 0, a
// truncated one (time limit, external stop) from V(final observation), which the collector
// evaluates and stores in next_values. Either way the advantage recursion stops there.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace rcbc::rl {

struct RolloutBuffer {
  using Mat = Eigen::MatrixXf;
  using Row = Eigen::RowVectorXf;

  Mat inputs;       // policy inputs (normalised observation [+ alpha]) at collection time, input x T
  Mat actions;      // raw sampled actions (before clipping to the Box) or indices, action x T
  Row log_probs;    // log pi_old(a|s)
  Row values;       // V(s_t)
  Row rewards;      // reward used for learning (env reward + shaping / GAIL bonus)
  Row env_rewards;  // env reward alone (for returns and constraints)
  Row next_values;  // V(s_{t+1}); V(final observation) if truncated; 0 if terminated
  std::vector<std::uint8_t> terminated;
  std::vector<std::uint8_t> truncated;
  std::vector<int> discrete_states;    // Step::discrete_state of s_t (-1 if none)
  std::vector<long long> episode_ids;  // trainer-wide episode counter of each step
  // 1 where the next stored step comes from another env (parallel collection): the advantage
  // recursion stops there as at an episode end (next_values holds V(s_{t+1}) of this env).
  std::vector<std::uint8_t> cut;
  Row advantages;  // filled by computeAdvantages()
  Row returns;     // advantages + values (critic targets)
  int size = 0;

  // Allocates for `capacity` steps once; later calls with the same sizes do not allocate.
  void reset(int input_size, int action_size, int capacity);
  int capacity() const { return static_cast<int>(inputs.cols()); }
  bool episodeEnds(int t) const { return terminated[t] || truncated[t]; }

  void computeAdvantages(double gamma, double gae_lambda);
};

// GAE over one buffer: delta_t = r_t + gamma * next_value_t - V_t,
// A_t = delta_t + gamma * lambda * (1 - end_t) * A_{t+1}, with A_T = 0 (the last stored step
// bootstraps through next_value), returns_t = A_t + V_t. end_t = terminated || truncated.
// All arrays have the same length (std::invalid_argument otherwise); arithmetic in double.
void computeGae(const Eigen::Ref<const Eigen::RowVectorXf>& rewards,
                const Eigen::Ref<const Eigen::RowVectorXf>& values,
                const Eigen::Ref<const Eigen::RowVectorXf>& next_values,
                const std::vector<std::uint8_t>& episode_ends, double gamma, double gae_lambda,
                Eigen::RowVectorXf& advantages, Eigen::RowVectorXf& returns);

}  // namespace rcbc::rl
