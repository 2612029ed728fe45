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

}  // namespace rcbc::rl
