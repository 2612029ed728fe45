#include "rcbc/nn/trainable_mlp.h"

#include <cmath>

#include "rcbc/nn/checkpoint.h"

namespace rcbc::nn {

TrainableMlp::TrainableMlp(const std::vector<int>& sizes, Rng& init_rng, double output_gain,
                           double learning_rate)
    : net_(sizes, Activation::Tanh) {
  params_.resize(net_.numParameters());
  net_.initialize(params_.data(), init_rng, std::sqrt(2.0), output_gain);
  AdamConfig config;
  config.learning_rate = learning_rate;
  adam_ = Adam<float>(net_.numParameters(), config);
}

const Matrix<float>& TrainableMlp::forward(const Eigen::Ref<const Matrix<float>>& inputs) const {
  return net_.forward(params_.data(), inputs, cache_);
}

void TrainableMlp::step(const Eigen::Ref<const Matrix<float>>& d_output) {
  grad_.setZero(net_.numParameters());
  net_.backward(params_.data(), cache_, d_output, grad_.data());
  adam_.step(params_, grad_);
}

void TrainableMlp::save(Checkpoint& checkpoint, const std::string& prefix) const {
  checkpoint.addTensor(prefix + "parameters", params_);
  checkpoint.addTensor(prefix + "adam/m", adam_.firstMoment());
  checkpoint.addTensor(prefix + "adam/v", adam_.secondMoment());
  checkpoint.addScalar(prefix + "adam/t", static_cast<double>(adam_.stepCount()));
}

void TrainableMlp::load(const Checkpoint& checkpoint, const std::string& prefix) {
  const auto n = params_.size();
  if (checkpoint.hasTensor(prefix + "parameters"))
    params_ = checkpoint.tensor(prefix + "parameters", n, 1).matrix().cast<float>();
  if (checkpoint.hasTensor(prefix + "adam/m")) {
    adam_.setState(static_cast<long long>(checkpoint.scalar(prefix + "adam/t")),
                   checkpoint.tensor(prefix + "adam/m", n, 1).matrix().cast<float>(),
                   checkpoint.tensor(prefix + "adam/v", n, 1).matrix().cast<float>());
  }
}

}  // namespace rcbc::nn
