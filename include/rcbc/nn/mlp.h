#pragma once
// Multi-layer perceptron over ONE flat parameter vector (MuJoCo-MPC style): the network is
// only a layout (layer sizes, offsets), the caller owns the parameters and the gradient, so
// actor, log-std and critic can share one vector, one Adam and one gradient-norm clip.
// Layout per layer l: W_l (out x in, column-major) then b_l (out).
// Batches are column-major, features x batch; a forward pass fills a caller-owned cache that
// keeps its buffers between calls (no heap allocation once the batch size is stable).
// Instantiated for float (training) and double (gradient checks).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "rcbc/common/random.h"

namespace rcbc::nn {

template <typename Scalar>
using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <typename Scalar>
using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
template <typename Scalar>
using RowVector = Eigen::Matrix<Scalar, 1, Eigen::Dynamic>;

enum class Activation { Identity, Tanh, Relu };
// "identity" | "tanh" | "relu"; anything else throws std::invalid_argument listing the choices.
Activation activationFromString(const std::string& name);
std::string toString(Activation activation);

// Buffers of one forward/backward pass. activations[0] is a copy of the input,
// activations[l+1] the output of layer l (after its activation).
template <typename Scalar>
struct MlpCache {
  std::vector<Matrix<Scalar>> activations;
  std::vector<Matrix<Scalar>> deltas;  // scratch for backward()
};

template <typename Scalar>
class Mlp {
 public:
  using Mat = Matrix<Scalar>;
  using Vec = Vector<Scalar>;

  Mlp() = default;
  // sizes = {input, hidden..., output}, at least 2 entries, all > 0 (std::invalid_argument otherwise).
  Mlp(std::vector<int> sizes, Activation hidden, Activation output = Activation::Identity);

  int inputSize() const { return sizes_.front(); }
  int outputSize() const { return sizes_.back(); }
  int numLayers() const { return static_cast<int>(sizes_.size()) - 1; }
  int numParameters() const { return num_parameters_; }
  const std::vector<int>& sizes() const { return sizes_; }
  Activation hiddenActivation() const { return hidden_; }
  Activation outputActivation() const { return output_; }

  // Orthogonal weights (as in SB3/CleanRL PPO) scaled by hidden_gain for hidden layers and
  // output_gain for the last layer; zero biases. params must hold numParameters() values.
  void initialize(Scalar* params, Rng& rng, double hidden_gain, double output_gain) const;

  // Returns cache.activations.back() (outputSize() x batch).
  const Mat& forward(const Scalar* params, const Eigen::Ref<const Mat>& input, MlpCache<Scalar>& cache) const;
  // Uses the cache of the last forward(). d_output: dLoss/dOutput (outputSize() x batch).
  // ADDS dLoss/dParams into grad (numParameters() values); writes dLoss/dInput if d_input != nullptr.
  void backward(const Scalar* params, MlpCache<Scalar>& cache, const Eigen::Ref<const Mat>& d_output,
                Scalar* grad, Mat* d_input = nullptr) const;

 private:
  std::vector<int> sizes_{1, 1};
  std::vector<int> offsets_{0};  // start of W_l in the flat vector
  Activation hidden_ = Activation::Tanh;
  Activation output_ = Activation::Identity;
  int num_parameters_ = 2;
};

extern template class Mlp<float>;
extern template class Mlp<double>;

}  // namespace rcbc::nn
