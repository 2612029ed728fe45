#pragma once
// Reward normalisation (CleanRL's NormalizeReward, SB3's VecNormalize): each learning reward is
// divided by the running std of the discounted return and clipped to +-10. Each env carries its
// own running return across iterations; one set of statistics. The critic then works in scaled
// units, so critic-based constraints cannot be combined with it (the RCBC algorithm refuses).
#include <string>
#include <vector>

#include "rcbc/nn/running_normalizer.h"
#include "rcbc/rl/rollout.h"

namespace rcbc::nn {
class Checkpoint;
}

namespace rcbc::rl {

class ReturnNormalizer {
 public:
  ReturnNormalizer(int num_envs, double gamma);
  // Rescales rollout.buffer.rewards in place, slice by slice in env order.
  void apply(Rollout& rollout);
  // Sections "<prefix>stats/..." and "<prefix>running_returns".
  void save(nn::Checkpoint& checkpoint, const std::string& prefix) const;
  void load(const nn::Checkpoint& checkpoint, const std::string& prefix);

 private:
  double gamma_;
  std::vector<double> running_returns_;  // per env
  nn::RunningNormalizer return_stats_{1};
};

}  // namespace rcbc::rl
