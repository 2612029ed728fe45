// Finite-difference checks (double) of the Gaussian and categorical heads, and sampling statistics.
#include <gtest/gtest.h>

#include <cmath>

#include "rcbc/nn/distributions.h"

using Gauss = rcbc::nn::DiagGaussian<double>;
using Cat = rcbc::nn::Categorical<double>;

namespace {
double relativeError(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / std::max(1e-12, a.norm() + b.norm());
}
Eigen::VectorXd flat(const Eigen::MatrixXd& m) {
  return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
}
}  // namespace

TEST(DiagGaussianTest, LogProbMatchesFormula) {
  Eigen::MatrixXd mean(2, 1), a(2, 1);
  mean << 0.5, -1.0;
  a << 0.0, 1.0;
  Eigen::VectorXd ls(2);
  ls << std::log(0.5), std::log(2.0);
  Eigen::RowVectorXd out(1);
  Gauss::logProb(mean, ls, a, out);
  const double expected = -0.5 * std::pow(0.5 / 0.5, 2) - std::log(0.5) - 0.5 * std::log(2 * M_PI) -
                          0.5 * std::pow(2.0 / 2.0, 2) - std::log(2.0) - 0.5 * std::log(2 * M_PI);
  EXPECT_NEAR(out[0], expected, 1e-12);
  EXPECT_NEAR(Gauss::entropy(ls), std::log(0.5) + std::log(2.0) + (1 + std::log(2 * M_PI)), 1e-12);
}

TEST(DiagGaussianTest, LogProbGradient) {
  rcbc::Rng rng(5);
  const int dim = 3, batch = 4;
  Eigen::MatrixXd mean(dim, batch), a(dim, batch);
  for (int i = 0; i < mean.size(); ++i) {
    mean.data()[i] = rcbc::nn::standardNormal(rng);
    a.data()[i] = rcbc::nn::standardNormal(rng);
  }
  Eigen::VectorXd ls(dim);
  ls << -0.3, 0.2, 0.7;
  Eigen::RowVectorXd g(batch);
  g << 1.0, -0.5, 2.0, 0.3;
  auto loss = [&](const Eigen::MatrixXd& m, const Eigen::VectorXd& s) {
    Eigen::RowVectorXd lp(batch);
    Gauss::logProb(m, s, a, lp);
    return lp.dot(g);
  };
  Eigen::MatrixXd d_mean;
  Eigen::VectorXd d_ls = Eigen::VectorXd::Zero(dim);
  Gauss::logProbGradient(mean, ls, a, g, d_mean, d_ls);
  const double h = 1e-6;
  Eigen::VectorXd fd_mean(mean.size()), fd_ls(dim);
  for (int i = 0; i < mean.size(); ++i) {
    Eigen::MatrixXd p = mean, m = mean;
    p.data()[i] += h;
    m.data()[i] -= h;
    fd_mean[i] = (loss(p, ls) - loss(m, ls)) / (2 * h);
  }
  for (int i = 0; i < dim; ++i) {
    Eigen::VectorXd p = ls, m = ls;
    p[i] += h;
    m[i] -= h;
    fd_ls[i] = (loss(mean, p) - loss(mean, m)) / (2 * h);
  }
  EXPECT_LT(relativeError(fd_mean, flat(d_mean)), 1e-6);
  EXPECT_LT(relativeError(fd_ls, d_ls), 1e-6);
}

TEST(DiagGaussianTest, SampleStatistics) {
  rcbc::Rng rng(9);
  Eigen::VectorXd mean(2), ls(2), x(2);
  mean << 1.0, -2.0;
  ls << std::log(0.5), std::log(3.0);
  const int n = 200000;
  Eigen::VectorXd s1 = Eigen::VectorXd::Zero(2), s2 = Eigen::VectorXd::Zero(2);
  for (int i = 0; i < n; ++i) {
    Gauss::sample(mean, ls, rng, x);
    s1 += x;
    s2 += x.cwiseProduct(x);
  }
  const Eigen::VectorXd m = s1 / n;
  const Eigen::VectorXd var = s2 / n - m.cwiseProduct(m);
  EXPECT_NEAR(m[0], 1.0, 0.01);
  EXPECT_NEAR(m[1], -2.0, 0.05);
  EXPECT_NEAR(var[0], 0.25, 0.01);
  EXPECT_NEAR(var[1], 9.0, 0.2);
}

TEST(CategoricalTest, LogProbEntropyAndGradient) {
  rcbc::Rng rng(13);
  const int k = 4, batch = 3;
  Eigen::MatrixXd logits(k, batch);
  for (int i = 0; i < logits.size(); ++i) logits.data()[i] = 2.0 * rcbc::nn::standardNormal(rng);
  Eigen::RowVectorXd actions(batch);
  actions << 0, 3, 2;
  Eigen::RowVectorXd lp(batch), h(batch);
  Cat::logProb(logits, actions, lp);
  Cat::entropy(logits, h);
  for (int j = 0; j < batch; ++j) {
    const Eigen::ArrayXd p = logits.col(j).array().exp() / logits.col(j).array().exp().sum();
    EXPECT_NEAR(lp[j], std::log(p[static_cast<int>(actions[j])]), 1e-12);
    EXPECT_NEAR(h[j], -(p * p.log()).sum(), 1e-12);
  }
  Eigen::RowVectorXd g_lp(batch), g_h(batch);
  g_lp << 0.7, -1.2, 0.4;
  g_h << -0.3, 0.5, 1.1;
  auto loss = [&](const Eigen::MatrixXd& z) {
    Eigen::RowVectorXd a(batch), b(batch);
    Cat::logProb(z, actions, a);
    Cat::entropy(z, b);
    return a.dot(g_lp) + b.dot(g_h);
  };
  Eigen::MatrixXd d;
  Cat::gradient(logits, actions, g_lp, g_h, d);
  const double step = 1e-6;
  Eigen::VectorXd fd(logits.size());
  for (int i = 0; i < logits.size(); ++i) {
    Eigen::MatrixXd p = logits, m = logits;
    p.data()[i] += step;
    m.data()[i] -= step;
    fd[i] = (loss(p) - loss(m)) / (2 * step);
  }
  EXPECT_LT(relativeError(fd, flat(d)), 1e-6);
}

TEST(CategoricalTest, SampleFrequenciesAndMode) {
  Eigen::VectorXd logits(3);
  logits << std::log(0.2), std::log(0.5), std::log(0.3);
  rcbc::Rng rng(1);
  std::vector<int> counts(3, 0);
  const int n = 100000;
  for (int i = 0; i < n; ++i) ++counts[Cat::sample(logits, rng)];
  EXPECT_NEAR(counts[0] / double(n), 0.2, 0.01);
  EXPECT_NEAR(counts[1] / double(n), 0.5, 0.01);
  EXPECT_NEAR(counts[2] / double(n), 0.3, 0.01);
  EXPECT_EQ(Cat::mode(logits), 1);
  Eigen::RowVectorXd bad(1), out(1);
  bad << 3;
  EXPECT_THROW(Cat::logProb(logits, bad, out), std::out_of_range);
}
