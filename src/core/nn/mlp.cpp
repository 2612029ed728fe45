#include "rcbc/nn/mlp.h"

#include <Eigen/QR>
#include <stdexcept>

#include "rcbc/nn/distributions.h"

namespace rcbc::nn {

Activation activationFromString(const std::string& name) {
  if (name == "identity") return Activation::Identity;
  if (name == "tanh") return Activation::Tanh;
  if (name == "relu") return Activation::Relu;
  throw std::invalid_argument("unknown activation '" + name + "' (choose identity, tanh or relu)");
}

std::string toString(Activation activation) {
  switch (activation) {
    case Activation::Identity:
      return "identity";
    case Activation::Tanh:
      return "tanh";
    case Activation::Relu:
      return "relu";
  }
  return "identity";
}

namespace {

template <typename Mat>
void applyActivation(Activation activation, Mat& x) {
  switch (activation) {
    case Activation::Identity:
      break;
    case Activation::Tanh:
      x.array() = x.array().tanh();
      break;
    case Activation::Relu:
      x.array() = x.array().max(typename Mat::Scalar(0));
      break;
  }
}

// delta *= f'(.) expressed through the activation's output y.
template <typename Mat>
void multiplyDerivative(Activation activation, const Mat& y, Mat& delta) {
  using S = typename Mat::Scalar;
  switch (activation) {
    case Activation::Identity:
      break;
    case Activation::Tanh:
      delta.array() *= S(1) - y.array().square();
      break;
    case Activation::Relu:
      delta.array() *= (y.array() > S(0)).template cast<S>();
      break;
  }
}

}  // namespace

template <typename Scalar>
Mlp<Scalar>::Mlp(std::vector<int> sizes, Activation hidden, Activation output)
    : sizes_(std::move(sizes)), hidden_(hidden), output_(output) {
  if (sizes_.size() < 2) throw std::invalid_argument("Mlp: need at least an input and an output size");
  for (int s : sizes_) {
    if (s <= 0) throw std::invalid_argument("Mlp: layer sizes must be positive");
  }
  offsets_.clear();
  int offset = 0;
  for (int l = 0; l + 1 < static_cast<int>(sizes_.size()); ++l) {
    offsets_.push_back(offset);
    offset += sizes_[l + 1] * sizes_[l] + sizes_[l + 1];
  }
  num_parameters_ = offset;
}

template <typename Scalar>
void Mlp<Scalar>::initialize(Scalar* params, Rng& rng, double hidden_gain, double output_gain) const {
  for (int l = 0; l < numLayers(); ++l) {
    const int in = sizes_[l], out = sizes_[l + 1];
    const int rows = std::max(in, out), cols = std::min(in, out);
    Eigen::MatrixXd g(rows, cols);
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i) g(i, j) = standardNormal(rng);
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
    Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(rows, cols);
    const Eigen::MatrixXd r = qr.matrixQR().topRows(cols).template triangularView<Eigen::Upper>();
    for (int j = 0; j < cols; ++j) {
      if (r(j, j) < 0) q.col(j) = -q.col(j);  // sign fix: Haar-uniform orthogonal matrix
    }
    const double gain = (l + 1 == numLayers()) ? output_gain : hidden_gain;
    Eigen::Map<Mat> w(params + offsets_[l], out, in);
    if (out >= in) {
      w = (gain * q).template cast<Scalar>();
    } else {
      w = (gain * q.transpose()).template cast<Scalar>();
    }
    Eigen::Map<Vec>(params + offsets_[l] + out * in, out).setZero();
  }
}

template <typename Scalar>
const typename Mlp<Scalar>::Mat& Mlp<Scalar>::forward(const Scalar* params,
                                                      const Eigen::Ref<const Mat>& input,
                                                      MlpCache<Scalar>& cache) const {
  if (input.rows() != inputSize()) {
    throw std::invalid_argument("Mlp::forward: input has " + std::to_string(input.rows()) +
                                " rows, expected " + std::to_string(inputSize()));
  }
  const int layers = numLayers();
  if (static_cast<int>(cache.activations.size()) != layers + 1) cache.activations.resize(layers + 1);
  cache.activations[0] = input;
  const Eigen::Index batch = input.cols();
  for (int l = 0; l < layers; ++l) {
    const int in = sizes_[l], out = sizes_[l + 1];
    Eigen::Map<const Mat> w(params + offsets_[l], out, in);
    Eigen::Map<const Vec> b(params + offsets_[l] + out * in, out);
    Mat& y = cache.activations[l + 1];
    y.resize(out, batch);
    y.noalias() = w * cache.activations[l];
    y.colwise() += b;
    applyActivation(l + 1 == layers ? output_ : hidden_, y);
  }
  return cache.activations.back();
}

template <typename Scalar>
void Mlp<Scalar>::backward(const Scalar* params, MlpCache<Scalar>& cache,
                           const Eigen::Ref<const Mat>& d_output, Scalar* grad, Mat* d_input) const {
  const int layers = numLayers();
  if (static_cast<int>(cache.activations.size()) != layers + 1 || d_output.rows() != outputSize() ||
      d_output.cols() != cache.activations.back().cols()) {
    throw std::invalid_argument("Mlp::backward: d_output does not match the last forward pass");
  }
  if (static_cast<int>(cache.deltas.size()) != layers) cache.deltas.resize(layers);
  Mat& top = cache.deltas[layers - 1];
  top = d_output;
  multiplyDerivative(output_, cache.activations[layers], top);
  for (int l = layers - 1; l >= 0; --l) {
    const int in = sizes_[l], out = sizes_[l + 1];
    Mat& delta = cache.deltas[l];
    Eigen::Map<Mat> dw(grad + offsets_[l], out, in);
    Eigen::Map<Vec> db(grad + offsets_[l] + out * in, out);
    dw.noalias() += delta * cache.activations[l].transpose();
    db.noalias() += delta.rowwise().sum();
    Eigen::Map<const Mat> w(params + offsets_[l], out, in);
    if (l > 0) {
      Mat& below = cache.deltas[l - 1];
      below.resize(in, delta.cols());
      below.noalias() = w.transpose() * delta;
      multiplyDerivative(hidden_, cache.activations[l], below);
    } else if (d_input != nullptr) {
      d_input->resize(in, delta.cols());
      d_input->noalias() = w.transpose() * delta;
    }
  }
}

template class Mlp<float>;
template class Mlp<double>;

}  // namespace rcbc::nn
