#pragma once
// Adam (Kingma & Ba) over a flat parameter vector with one step counter and bias correction,
// and global gradient-norm clipping (as PPO's max_grad_norm).
#include <Eigen/Core>

namespace rcbc::nn {

struct AdamConfig {
  double learning_rate = 3e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-5;  // PyTorch default is 1e-8; SB3/CleanRL PPO use 1e-5
};

template <typename Scalar>
class Adam {
 public:
  using Vec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  Adam() = default;
  Adam(int num_parameters, const AdamConfig& config);

  // params -= lr * m_hat / (sqrt(v_hat) + eps), with m_hat = m / (1 - beta1^t), v_hat = v / (1 - beta2^t).
  // Sizes must equal num_parameters (std::invalid_argument otherwise).
  void step(Eigen::Ref<Vec> params, const Eigen::Ref<const Vec>& grad);

  void setLearningRate(double lr) { config_.learning_rate = lr; }
  const AdamConfig& config() const { return config_; }
  long long stepCount() const { return t_; }
  // State access for checkpoints.
  const Vec& firstMoment() const { return m_; }
  const Vec& secondMoment() const { return v_; }
  void setState(long long step_count, const Vec& m, const Vec& v);

 private:
  AdamConfig config_;
  Vec m_, v_;
  long long t_ = 0;
};

// Scales grad in place so that its L2 norm is at most max_norm; returns the norm before clipping.
// max_norm <= 0 disables clipping.
template <typename Scalar>
double clipGradientNorm(Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> grad, double max_norm);

extern template class Adam<float>;
extern template class Adam<double>;

}  // namespace rcbc::nn
