#include "rcbc/ros/rollout_messages.h"

#include <algorithm>
#include <stdexcept>

#include "rcbc/nn/checkpoint.h"

namespace rcbc_ros {

namespace {

constexpr const char* kPrefix = "policy/";

// Columns [from, from + n) of a column-major matrix, flattened.
template <typename Matrix, typename Out>
void appendColumns(const Matrix& m, int from, int n, std::vector<Out>& out) {
  const auto block = m.middleCols(from, n);
  out.resize(static_cast<std::size_t>(block.size()));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < block.rows(); ++i) out[static_cast<std::size_t>(j) * block.rows() + i] = block(i, j);
}

template <typename Row, typename Out>
void appendSegment(const Row& r, int from, int n, std::vector<Out>& out) {
  out.assign(r.data() + from, r.data() + from + n);
}

template <typename In, typename Matrix>
void readColumns(const std::vector<In>& in, int rows, int to, int n, Matrix& m, const char* field) {
  if (in.size() != static_cast<std::size_t>(rows) * n)
    throw std::invalid_argument(std::string("RolloutBatch.") + field + " has " + std::to_string(in.size()) +
                                " values, expected " + std::to_string(rows) + " x " + std::to_string(n));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < rows; ++i) m(i, to + j) = in[static_cast<std::size_t>(j) * rows + i];
}

template <typename In, typename Out>
void readSegment(const std::vector<In>& in, int to, int n, Out& out, const char* field) {
  if (in.size() != static_cast<std::size_t>(n))
    throw std::invalid_argument(std::string("RolloutBatch.") + field + " has " + std::to_string(in.size()) +
                                " values, expected " + std::to_string(n));
  std::copy(in.begin(), in.end(), out.begin() + to);
}

// One finished episode each way, field for field.
rcbc::FinishedEpisode toMsg(const rcbc::rl::FinishedEpisode& e) {
  rcbc::FinishedEpisode m;
  m.id = e.id;
  m.env_return = e.env_return;
  m.discounted_return = e.discounted_return;
  m.length = e.length;
  m.alpha = e.alpha;
  m.old_start_value = e.old_start_value;
  return m;
}

rcbc::rl::FinishedEpisode fromMsg(const rcbc::FinishedEpisode& m) {
  rcbc::rl::FinishedEpisode e;
  e.id = m.id;
  e.env_return = m.env_return;
  e.discounted_return = m.discounted_return;
  e.length = m.length;
  e.alpha = m.alpha;
  e.old_start_value = m.old_start_value;
  return e;
}

}  // namespace

std::vector<std::uint8_t> policyLayout(const Policy& policy) {
  rcbc::nn::Checkpoint cp;
  policy.save(cp, kPrefix);
  const std::string image = cp.serialize();
  return std::vector<std::uint8_t>(image.begin(), image.end());
}

Policy policyFromLayout(const std::vector<std::uint8_t>& image) {
  return Policy::load(
      rcbc::nn::Checkpoint::parse(std::string(image.begin(), image.end()), "JoinRollout.policy_layout"),
      kPrefix);
}

void fillPolicyState(const Policy& policy, rcbc::PolicyBroadcast& msg) {
  const auto& p = policy.parameters();
  msg.parameters.assign(p.data(), p.data() + p.size());
  const auto& n = policy.normalizer();
  msg.normalizer_count = n.count();
  msg.normalizer_mean.assign(n.mean().data(), n.mean().data() + n.size());
  msg.normalizer_m2.assign(n.m2().data(), n.m2().data() + n.size());
}

void applyPolicyState(const rcbc::PolicyBroadcast& msg, Policy& policy) {
  if (msg.parameters.size() != static_cast<std::size_t>(policy.numParameters()))
    throw std::invalid_argument("PolicyBroadcast has " + std::to_string(msg.parameters.size()) +
                                " parameters, the policy from the join answer " +
                                std::to_string(policy.numParameters()));
  policy.parameters() = Eigen::Map<const Eigen::VectorXf>(msg.parameters.data(), policy.numParameters());
  const auto vec = [](const std::vector<double>& v) {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())).eval();
  };
  policy.normalizer().setState(msg.normalizer_count, vec(msg.normalizer_mean), vec(msg.normalizer_m2));
}

std::vector<rcbc::RolloutBatch> sliceBatches(const rcbc::rl::RolloutSlice& slice, int batch_steps) {
  std::vector<rcbc::RolloutBatch> batches;
  const rcbc::rl::RolloutBuffer& s = slice.steps;
  const int obs_size = static_cast<int>(slice.observations.rows());
  std::size_t state_index = 0;  // observation_states are in step order, one per step with a state
  for (int from = 0; from < slice.size(); from += batch_steps) {
    const int n = std::min(batch_steps, slice.size() - from);
    rcbc::RolloutBatch b;
    b.slice_begin = slice.begin;
    b.slice_end = slice.end;
    b.begin = slice.begin + from;
    b.end = b.begin + n;
    appendColumns(s.inputs, from, n, b.inputs);
    appendColumns(s.actions, from, n, b.actions);
    appendSegment(s.log_probs, from, n, b.log_probs);
    appendSegment(s.values, from, n, b.values);
    appendSegment(s.next_values, from, n, b.next_values);
    appendSegment(s.rewards, from, n, b.rewards);
    appendSegment(s.env_rewards, from, n, b.env_rewards);
    b.terminated.assign(s.terminated.begin() + from, s.terminated.begin() + from + n);
    b.truncated.assign(s.truncated.begin() + from, s.truncated.begin() + from + n);
    b.discrete_states.assign(s.discrete_states.begin() + from, s.discrete_states.begin() + from + n);
    b.episode_ids.assign(s.episode_ids.begin() + from, s.episode_ids.begin() + from + n);
    b.pair_alpha.assign(slice.pair_alpha.begin() + from, slice.pair_alpha.begin() + from + n);
    if (slice.observed > 0) appendColumns(slice.observations, from, n, b.observations);
    // The states of this batch's steps: as many as its steps with a discrete state.
    const auto with_state =
        std::count_if(b.discrete_states.begin(), b.discrete_states.end(), [](int d) { return d >= 0; });
    for (long k = 0; k < with_state && state_index < slice.observation_states.size(); ++k, ++state_index) {
      const auto& [key, state] = slice.observation_states[state_index];
      const auto* values = reinterpret_cast<const double*>(key.data());
      b.state_observations.insert(b.state_observations.end(), values, values + obs_size);
      b.states.push_back(state);
    }
    if (b.end == slice.end) {
      for (const auto& e : slice.finished) b.finished.push_back(toMsg(e));
      b.metric_sums = slice.metric_sums;
      b.divergences = slice.divergences;
    }
    batches.push_back(std::move(b));
  }
  return batches;
}

SliceAssembly::SliceAssembly(int begin, int end, int input_size, int action_size, int observation_size,
                             std::size_t metrics)
    : next_(begin), input_size_(input_size), action_size_(action_size), observation_size_(observation_size) {
  slice_.reset(begin, end, input_size, action_size, observation_size, metrics, false);
}

bool SliceAssembly::add(const rcbc::RolloutBatch& b) {
  if (complete_) throw std::invalid_argument("RolloutBatch after the slice was complete");
  if (b.slice_begin != slice_.begin || b.slice_end != slice_.end || b.begin != next_ || b.end <= b.begin ||
      b.end > slice_.end)
    throw std::invalid_argument("RolloutBatch of steps [" + std::to_string(b.begin) + ", " +
                                std::to_string(b.end) + ") of slice [" + std::to_string(b.slice_begin) +
                                ", " + std::to_string(b.slice_end) + "), expected steps from " +
                                std::to_string(next_) + " of [" + std::to_string(slice_.begin) + ", " +
                                std::to_string(slice_.end) + ")");
  const int to = b.begin - slice_.begin, n = b.end - b.begin;
  rcbc::rl::RolloutBuffer& s = slice_.steps;
  readColumns(b.inputs, input_size_, to, n, s.inputs, "inputs");
  readColumns(b.actions, action_size_, to, n, s.actions, "actions");
  readSegment(b.log_probs, to, n, s.log_probs, "log_probs");
  readSegment(b.values, to, n, s.values, "values");
  readSegment(b.next_values, to, n, s.next_values, "next_values");
  readSegment(b.rewards, to, n, s.rewards, "rewards");
  readSegment(b.env_rewards, to, n, s.env_rewards, "env_rewards");
  readSegment(b.terminated, to, n, s.terminated, "terminated");
  readSegment(b.truncated, to, n, s.truncated, "truncated");
  readSegment(b.discrete_states, to, n, s.discrete_states, "discrete_states");
  readSegment(b.episode_ids, to, n, s.episode_ids, "episode_ids");
  readSegment(b.pair_alpha, to, n, slice_.pair_alpha, "pair_alpha");
  if (!b.observations.empty()) {
    if (slice_.observed != to)
      throw std::invalid_argument(
          "RolloutBatch.observations: some batches of the slice carry them, some not");
    readColumns(b.observations, observation_size_, to, n, slice_.observations, "observations");
    slice_.observed += n;
  }
  if (b.state_observations.size() != b.states.size() * static_cast<std::size_t>(observation_size_))
    throw std::invalid_argument(
        "RolloutBatch.state_observations: " + std::to_string(b.state_observations.size()) + " values for " +
        std::to_string(b.states.size()) + " states");
  for (std::size_t k = 0; k < b.states.size(); ++k) {
    const Eigen::Map<const Eigen::VectorXd> observation(b.state_observations.data() + k * observation_size_,
                                                        observation_size_);
    slice_.observation_states.emplace_back(rcbc::rl::observationKey(observation), b.states[k]);
  }
  next_ = b.end;
  if (next_ < slice_.end) return false;
  for (const auto& m : b.finished) slice_.finished.push_back(fromMsg(m));
  if (b.metric_sums.size() != slice_.metric_sums.size())
    throw std::invalid_argument("RolloutBatch.metric_sums has " + std::to_string(b.metric_sums.size()) +
                                " values, the env has " + std::to_string(slice_.metric_sums.size()) +
                                " metrics");
  slice_.metric_sums = b.metric_sums;
  slice_.divergences = b.divergences;
  complete_ = true;
  return true;
}

}  // namespace rcbc_ros
