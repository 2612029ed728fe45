#include "rcbc/nn/adam.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rcbc::nn {

template <typename Scalar>
Adam<Scalar>::Adam(int num_parameters, const AdamConfig& config)
    : config_(config), m_(Vec::Zero(num_parameters)), v_(Vec::Zero(num_parameters)) {
  if (num_parameters < 0) throw std::invalid_argument("Adam: negative parameter count");
}

template <typename Scalar>
void Adam<Scalar>::step(Eigen::Ref<Vec> params, const Eigen::Ref<const Vec>& grad) {
  if (params.size() != m_.size() || grad.size() != m_.size()) {
    throw std::invalid_argument("Adam::step: expected " + std::to_string(m_.size()) +
                                " parameters and gradients, got " + std::to_string(params.size()) + " and " +
                                std::to_string(grad.size()));
  }
  ++t_;
  const Scalar b1 = static_cast<Scalar>(config_.beta1), b2 = static_cast<Scalar>(config_.beta2);
  m_.array() = b1 * m_.array() + (Scalar(1) - b1) * grad.array();
  v_.array() = b2 * v_.array() + (Scalar(1) - b2) * grad.array().square();
  const double bc1 = 1.0 - std::pow(config_.beta1, static_cast<double>(t_));
  const double bc2 = 1.0 - std::pow(config_.beta2, static_cast<double>(t_));
  const Scalar step = static_cast<Scalar>(config_.learning_rate / bc1);
  const Scalar inv_sqrt_bc2 = static_cast<Scalar>(1.0 / std::sqrt(bc2));
  const Scalar eps = static_cast<Scalar>(config_.epsilon);
  params.array() -= step * m_.array() / (v_.array().sqrt() * inv_sqrt_bc2 + eps);
}

template <typename Scalar>
void Adam<Scalar>::setState(long long step_count, const Vec& m, const Vec& v) {
  if (m.size() != m_.size() || v.size() != v_.size() || step_count < 0) {
    throw std::invalid_argument("Adam::setState: state does not match " + std::to_string(m_.size()) +
                                " parameters");
  }
  t_ = step_count;
  m_ = m;
  v_ = v;
}

template <typename Scalar>
double clipGradientNorm(Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> grad, double max_norm) {
  double sq = 0.0;
  for (Eigen::Index i = 0; i < grad.size(); ++i)
    sq += static_cast<double>(grad[i]) * static_cast<double>(grad[i]);
  const double norm = std::sqrt(sq);
  if (max_norm > 0.0 && norm > max_norm) {
    grad *= static_cast<Scalar>(max_norm / (norm + 1e-6));
  }
  return norm;
}

template class Adam<float>;
template class Adam<double>;
template double clipGradientNorm<float>(Eigen::Ref<Eigen::VectorXf>, double);
template double clipGradientNorm<double>(Eigen::Ref<Eigen::VectorXd>, double);

}  // namespace rcbc::nn
