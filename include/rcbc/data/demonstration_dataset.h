#pragma once
// Demonstrations as (observation, action) pairs with episode boundaries. Column-major:
// column i of observations/actions is pair i, matching the nn batch layout (features x batch).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace rcbc::data {

class DemonstrationDataset {
 public:
  using ConstColumns = Eigen::Block<const Eigen::MatrixXd, Eigen::Dynamic, Eigen::Dynamic, true>;

  DemonstrationDataset() = default;
  DemonstrationDataset(int observation_size, int action_size);

  // Appends one pair; done marks the last pair of an episode.
  void add(const Eigen::VectorXd& observation, const Eigen::VectorXd& action, double reward, bool done);
  // Appends all pairs of another dataset with the same sizes (throws std::invalid_argument otherwise).
  void append(const DemonstrationDataset& other);

  int size() const { return static_cast<int>(rewards_.size()); }
  bool empty() const { return rewards_.empty(); }
  int observationSize() const { return observation_size_; }
  int actionSize() const { return action_size_; }
  // Views of the first size() columns.
  ConstColumns observations() const { return observations_.leftCols(size()); }
  ConstColumns actions() const { return actions_.leftCols(size()); }
  const std::vector<double>& rewards() const { return rewards_; }
  const std::vector<bool>& dones() const { return dones_; }
  // Index of the first pair of each episode.
  std::vector<int> episodeStarts() const;
  int numEpisodes() const { return static_cast<int>(episodeStarts().size()); }

  // The paper's noise injection (section 4.2): a copy in which `count` distinct pairs chosen
  // uniformly at random (seeded) have their actions negated. Throws if count > size().
  DemonstrationDataset withNegatedActions(int count, std::uint64_t seed,
                                          std::vector<int>* chosen = nullptr) const;

 private:
  int observation_size_ = 0;
  int action_size_ = 0;
  Eigen::MatrixXd observations_;  // capacity grows geometrically; size() columns are valid
  Eigen::MatrixXd actions_;
  std::vector<double> rewards_;
  std::vector<bool> dones_;
};

}  // namespace rcbc::data
