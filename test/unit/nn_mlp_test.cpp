// Finite-difference gradient checks (double) for the MLP, every activation, and Adam / clipping.
#include <gtest/gtest.h>

#include <cmath>

#include "rcbc/nn/adam.h"
#include "rcbc/nn/distributions.h"
#include "rcbc/nn/mlp.h"

using rcbc::nn::Activation;
using MlpD = rcbc::nn::Mlp<double>;

namespace {

double relativeError(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / std::max(1e-12, a.norm() + b.norm());
}

// Loss = sum(output .* weights) so dLoss/dOutput = weights.
struct MlpCase {
  std::vector<int> sizes;
  Activation hidden;
  Activation output;
};

void checkMlpGradient(const MlpCase& c) {
  MlpD net(c.sizes, c.hidden, c.output);
  rcbc::Rng rng(7);
  Eigen::VectorXd params(net.numParameters());
  net.initialize(params.data(), rng, std::sqrt(2.0), 1.0);
  // Non-zero biases so every term of the layout is exercised.
  for (int i = 0; i < params.size(); ++i) params[i] += 0.05 * rcbc::nn::standardNormal(rng);
  const int batch = 5;
  Eigen::MatrixXd x(net.inputSize(), batch), w(net.outputSize(), batch);
  for (int i = 0; i < x.size(); ++i) x.data()[i] = rcbc::nn::standardNormal(rng);
  for (int i = 0; i < w.size(); ++i) w.data()[i] = rcbc::nn::standardNormal(rng);

  rcbc::nn::MlpCache<double> cache;
  auto loss = [&](const Eigen::VectorXd& p, const Eigen::MatrixXd& in) {
    rcbc::nn::MlpCache<double> c2;
    return net.forward(p.data(), in, c2).cwiseProduct(w).sum();
  };
  net.forward(params.data(), x, cache);
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(net.numParameters());
  Eigen::MatrixXd d_input;
  net.backward(params.data(), cache, w, grad.data(), &d_input);

  const double h = 1e-6;
  Eigen::VectorXd fd(params.size());
  for (int i = 0; i < params.size(); ++i) {
    Eigen::VectorXd p = params, m = params;
    p[i] += h;
    m[i] -= h;
    fd[i] = (loss(p, x) - loss(m, x)) / (2 * h);
  }
  EXPECT_LT(relativeError(fd, grad), 1e-6) << rcbc::nn::toString(c.hidden);

  Eigen::VectorXd fd_in(x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::MatrixXd p = x, m = x;
    p.data()[i] += h;
    m.data()[i] -= h;
    fd_in[i] = (loss(params, p) - loss(params, m)) / (2 * h);
  }
  EXPECT_LT(relativeError(fd_in, Eigen::Map<Eigen::VectorXd>(d_input.data(), d_input.size())), 1e-6);

  // backward() accumulates: a second call doubles the gradient.
  Eigen::VectorXd twice = grad;
  net.forward(params.data(), x, cache);
  net.backward(params.data(), cache, w, twice.data());
  EXPECT_LT(relativeError(twice, 2 * grad), 1e-12);
}

}  // namespace

TEST(MlpTest, GradientTanh) { checkMlpGradient({{4, 8, 6, 3}, Activation::Tanh, Activation::Identity}); }
TEST(MlpTest, GradientRelu) { checkMlpGradient({{3, 7, 5, 2}, Activation::Relu, Activation::Identity}); }
TEST(MlpTest, GradientTanhOutput) { checkMlpGradient({{2, 5, 4}, Activation::Relu, Activation::Tanh}); }
TEST(MlpTest, GradientSingleLayer) { checkMlpGradient({{5, 3}, Activation::Tanh, Activation::Identity}); }

TEST(MlpTest, LayoutAndOrthogonalInit) {
  MlpD net({4, 64, 64, 1}, Activation::Tanh);
  EXPECT_EQ(net.numParameters(), 4 * 64 + 64 + 64 * 64 + 64 + 64 + 1);
  rcbc::Rng rng(3);
  Eigen::VectorXd p(net.numParameters());
  net.initialize(p.data(), rng, 2.0, 0.5);
  // Second layer W (64x64) is gain * orthogonal: W^T W = gain^2 I.
  Eigen::Map<const Eigen::MatrixXd> w2(p.data() + 4 * 64 + 64, 64, 64);
  EXPECT_LT((w2.transpose() * w2 - 4.0 * Eigen::MatrixXd::Identity(64, 64)).norm(), 1e-9);
  // First layer (64x4) has orthogonal columns.
  Eigen::Map<const Eigen::MatrixXd> w1(p.data(), 64, 4);
  EXPECT_LT((w1.transpose() * w1 - 4.0 * Eigen::MatrixXd::Identity(4, 4)).norm(), 1e-9);
  EXPECT_EQ(Eigen::Map<const Eigen::VectorXd>(p.data() + 4 * 64, 64).norm(), 0.0);
}

TEST(MlpTest, FloatMatchesDouble) {
  MlpD net({4, 16, 2}, Activation::Tanh);
  rcbc::nn::Mlp<float> netf({4, 16, 2}, Activation::Tanh);
  rcbc::Rng rng(11);
  Eigen::VectorXd p(net.numParameters());
  net.initialize(p.data(), rng, 1.0, 1.0);
  Eigen::VectorXf pf = p.cast<float>();
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(4, 3);
  rcbc::nn::MlpCache<double> c;
  rcbc::nn::MlpCache<float> cf;
  const Eigen::MatrixXd yd = net.forward(p.data(), x, c);
  const Eigen::MatrixXf yf = netf.forward(pf.data(), x.cast<float>(), cf);
  EXPECT_LT((yd - yf.cast<double>()).norm(), 1e-5);
}

TEST(MlpTest, RejectsBadInput) {
  EXPECT_THROW(MlpD({4}, Activation::Tanh), std::invalid_argument);
  EXPECT_THROW(MlpD({4, 0, 1}, Activation::Tanh), std::invalid_argument);
  MlpD net({3, 2}, Activation::Tanh);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(net.numParameters());
  rcbc::nn::MlpCache<double> c;
  EXPECT_THROW(net.forward(p.data(), Eigen::MatrixXd::Zero(4, 1), c), std::invalid_argument);
  EXPECT_THROW(rcbc::nn::activationFromString("sigmoid"), std::invalid_argument);
  EXPECT_EQ(rcbc::nn::activationFromString("relu"), Activation::Relu);
}

TEST(AdamTest, MatchesHandComputedSteps) {
  rcbc::nn::AdamConfig cfg;
  cfg.learning_rate = 0.1;
  cfg.beta1 = 0.9;
  cfg.beta2 = 0.999;
  cfg.epsilon = 1e-8;
  rcbc::nn::Adam<double> adam(2, cfg);
  Eigen::VectorXd p(2);
  p << 1.0, -2.0;
  Eigen::VectorXd g(2);
  g << 0.5, -0.1;
  adam.step(p, g);
  // t=1: m_hat = g, v_hat = g^2 -> p -= 0.1 * g / (|g| + 1e-8)
  EXPECT_NEAR(p[0], 1.0 - 0.1 * 0.5 / (0.5 + 1e-8), 1e-12);
  EXPECT_NEAR(p[1], -2.0 + 0.1 * 0.1 / (0.1 + 1e-8), 1e-12);
  Eigen::VectorXd g2(2);
  g2 << -1.0, 0.3;
  adam.step(p, g2);
  // t=2 by hand: m = 0.9*0.1*g + 0.1*g2, v = 0.999*0.001*g^2 + 0.001*g2^2
  // component 0: m = 0.045 - 0.1 = -0.055, v = 0.000249750 + 0.001 = 0.00124975
  // m_hat = -0.055/0.19 = -0.289473684, v_hat = 0.00124975/0.001999 = 0.625187594
  const double p0 =
      1.0 - 0.1 * 0.5 / (0.5 + 1e-8) - 0.1 * (-0.289473684210526) / (std::sqrt(0.625187593796898) + 1e-8);
  EXPECT_NEAR(p[0], p0, 1e-9);
  EXPECT_EQ(adam.stepCount(), 2);
  EXPECT_THROW(adam.step(p, Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST(AdamTest, GradientNormClipping) {
  Eigen::VectorXd g(3);
  g << 3.0, 4.0, 0.0;
  const double norm = rcbc::nn::clipGradientNorm<double>(g, 0.5);
  EXPECT_DOUBLE_EQ(norm, 5.0);
  EXPECT_NEAR(g.norm(), 0.5, 1e-6);
  EXPECT_NEAR(g[0] / g[1], 0.75, 1e-12);  // direction kept
  Eigen::VectorXd small(2);
  small << 0.1, 0.1;
  rcbc::nn::clipGradientNorm<double>(small, 0.5);
  EXPECT_DOUBLE_EQ(small[0], 0.1);  // under the bound: untouched
}
