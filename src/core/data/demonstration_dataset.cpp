#include "rcbc/data/demonstration_dataset.h"

#include <algorithm>
#include <numeric>
#include <random>
#include <stdexcept>

#include "rcbc/common/random.h"

namespace rcbc::data {

DemonstrationDataset::DemonstrationDataset(int observation_size, int action_size)
    : observation_size_(observation_size), action_size_(action_size) {
  if (observation_size <= 0 || action_size <= 0) {
    throw std::invalid_argument("DemonstrationDataset: observation and action sizes must be positive");
  }
}

void DemonstrationDataset::add(const Eigen::VectorXd& observation, const Eigen::VectorXd& action,
                               double reward, bool done) {
  if (observation.size() != observation_size_ || action.size() != action_size_) {
    throw std::invalid_argument("DemonstrationDataset::add: pair has observation size " +
                                std::to_string(observation.size()) + " and action size " +
                                std::to_string(action.size()) + ", the dataset holds " +
                                std::to_string(observation_size_) + " and " + std::to_string(action_size_));
  }
  const int n = size();
  if (n == observations_.cols()) {
    const int capacity = std::max(64, 2 * n);
    observations_.conservativeResize(observation_size_, capacity);
    actions_.conservativeResize(action_size_, capacity);
  }
  observations_.col(n) = observation;
  actions_.col(n) = action;
  rewards_.push_back(reward);
  dones_.push_back(done);
}

void DemonstrationDataset::append(const DemonstrationDataset& other) {
  if (other.empty()) return;
  if (empty() && observation_size_ == 0) {
    *this = DemonstrationDataset(other.observation_size_, other.action_size_);
  }
  for (int i = 0; i < other.size(); ++i) {
    add(other.observations_.col(i), other.actions_.col(i), other.rewards_[i], other.dones_[i]);
  }
}

std::vector<int> DemonstrationDataset::episodeStarts() const {
  std::vector<int> starts;
  bool at_start = true;
  for (int i = 0; i < size(); ++i) {
    if (at_start) starts.push_back(i);
    at_start = dones_[i];
  }
  return starts;
}

DemonstrationDataset DemonstrationDataset::withNegatedActions(int count, std::uint64_t seed,
                                                              std::vector<int>* chosen) const {
  if (count < 0 || count > size()) {
    throw std::invalid_argument("DemonstrationDataset::withNegatedActions: cannot choose " +
                                std::to_string(count) + " of " + std::to_string(size()) + " pairs");
  }
  std::vector<int> index(size());
  std::iota(index.begin(), index.end(), 0);
  Rng rng(seed);
  // Partial Fisher-Yates: the first `count` entries are a uniform sample without replacement.
  for (int i = 0; i < count; ++i) {
    std::uniform_int_distribution<int> pick(i, size() - 1);
    std::swap(index[i], index[pick(rng)]);
  }
  DemonstrationDataset noisy = *this;
  for (int i = 0; i < count; ++i) noisy.actions_.col(index[i]) *= -1.0;
  if (chosen) chosen->assign(index.begin(), index.begin() + count);
  return noisy;
}

}  // namespace rcbc::data
