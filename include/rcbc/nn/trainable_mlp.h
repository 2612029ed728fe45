#pragma once
// A tanh MLP with one flat parameter vector and its own Adam, for the small networks trained
// beside the policy (GAIL's discriminator, the lambda(s) network). Saved with its Adam state.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "rcbc/common/random.h"
#include "rcbc/nn/adam.h"
#include "rcbc/nn/mlp.h"

namespace rcbc::nn {

class Checkpoint;

class TrainableMlp {
 public:
  TrainableMlp() = default;
  // sizes: input, hidden..., output. Weights initialised with gain sqrt(2) (output_gain last).
  TrainableMlp(const std::vector<int>& sizes, Rng& init_rng, double output_gain, double learning_rate);
  Eigen::VectorXf& parameters() { return params_; }
  const Matrix<float>& forward(const Eigen::Ref<const Matrix<float>>& inputs) const;
  // One Adam step on the gradient of the loss whose dLoss/dOutput is d_output (after forward()).
  void step(const Eigen::Ref<const Matrix<float>>& d_output);
  // "<prefix>parameters" and "<prefix>adam/{m,v,t}"; load() keeps what the file does not hold.
  void save(Checkpoint& checkpoint, const std::string& prefix) const;
  void load(const Checkpoint& checkpoint, const std::string& prefix);

 private:
  Mlp<float> net_;
  Eigen::VectorXf params_, grad_;
  Adam<float> adam_;
  mutable MlpCache<float> cache_;
};

}  // namespace rcbc::nn
