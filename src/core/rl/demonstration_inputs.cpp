#include "rcbc/rl/demonstration_inputs.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rcbc::rl {

DemonstrationInputs::DemonstrationInputs(const data::DemonstrationDataset* demonstrations,
                                         const envs::Env& env) {
  if (demonstrations == nullptr || demonstrations->empty()) return;
  const envs::Space obs_space = env.observationSpace();
  const envs::Space act_space = env.actionSpace();
  if (demonstrations->observationSize() != obs_space.size ||
      demonstrations->actionSize() != act_space.vectorSize()) {
    throw std::invalid_argument("Trainer: demonstrations have observation/action sizes " +
                                std::to_string(demonstrations->observationSize()) + "/" +
                                std::to_string(demonstrations->actionSize()) + ", env " + env.name() +
                                " has " + std::to_string(obs_space.size) + "/" +
                                std::to_string(act_space.vectorSize()));
  }
  actions_ = demonstrations->actions().cast<float>();
  if (act_space.kind == envs::Space::Kind::Discrete) {
    for (Eigen::Index j = 0; j < actions_.cols(); ++j) {
      const float a = actions_(0, j);
      if (a < 0 || a >= static_cast<float>(act_space.size) || a != std::floor(a)) {
        throw std::invalid_argument("Trainer: demonstration " + std::to_string(j) + " has action " +
                                    std::to_string(a) + ", not an index of env " + env.name() + "'s " +
                                    std::to_string(act_space.size) + " actions");
      }
    }
  }
  demonstrations_ = demonstrations;
  const std::vector<bool>& dones = demonstrations->dones();
  for (int order = 1; order <= 2; ++order) {
    for (int j = 0; j + order < demonstrations->size(); ++j) {
      bool fits = true;
      for (int i = j; i < j + order; ++i) fits = fits && !dones[i];
      if (fits) run_starts_[order - 1].push_back(j);
    }
  }
}

void DemonstrationInputs::refresh(const Policy& policy, double alpha) {
  if (!empty()) policy.makeInputs(demonstrations_->observations(), alpha, inputs_);
}

double DemonstrationInputs::meanNll(const Policy& policy) const {
  Eigen::RowVectorXf log_probs;
  policy.logProbs(inputs_, actions_, log_probs);
  return -static_cast<double>(log_probs.mean());
}

void DemonstrationInputs::sample(int size, Rng& rng, BcBatch<float>& batch,
                                 const std::function<float(int k, int j)>& weigh) const {
  batch.inputs.resize(inputs_.rows(), size);
  batch.actions.resize(actions_.rows(), size);
  batch.weights.resize(size);
  for (int k = 0; k < size; ++k) {
    const int j = uniformIndex(rng, this->size());
    batch.inputs.col(k) = inputs_.col(j);
    batch.actions.col(k) = actions_.col(j);
    batch.weights[k] = weigh(k, j);
  }
}

void DemonstrationInputs::sampleRuns(int count, int order, Rng& rng, SmoothnessBatch<float>& batch) const {
  if (order < 1 || order > 2 || run_starts_[order - 1].empty()) {
    throw std::invalid_argument("Trainer: rcbc.demo_smoothness needs a demonstrated episode of more than " +
                                std::to_string(order) + " pairs");
  }
  const std::vector<int>& starts = run_starts_[order - 1];
  batch.run_weights.resize(0);  // freshly drawn runs are unweighted
  for (int i = 0; i <= order; ++i) batch.steps[i].resize(inputs_.rows(), count);
  for (int k = 0; k < count; ++k) {
    const int j = starts[uniformIndex(rng, static_cast<int>(starts.size()))];
    for (int i = 0; i <= order; ++i) batch.steps[i].col(k) = inputs_.col(j + i);
  }
}

}  // namespace rcbc::rl
