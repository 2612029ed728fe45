#include "rcbc/nn/distributions.h"

#include <cmath>
#include <stdexcept>

namespace rcbc::nn {

namespace {
constexpr double kLog2Pi = 1.8378770664093454836;
constexpr double kTwoPi = 6.2831853071795864769;
}  // namespace

double uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double standardNormal(Rng& rng) {
  // Box-Muller; 1 - u keeps the log argument in (0, 1].
  const double u1 = 1.0 - uniform01(rng);
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

template <typename Scalar>
void DiagGaussian<Scalar>::logProb(const Eigen::Ref<const Mat>& mean, const Eigen::Ref<const Vec>& log_std,
                                   const Eigen::Ref<const Mat>& actions, Eigen::Ref<Row> out) {
  const Eigen::Index dim = mean.rows(), batch = mean.cols();
  const Scalar constant = static_cast<Scalar>(-0.5 * kLog2Pi * static_cast<double>(dim)) - log_std.sum();
  for (Eigen::Index j = 0; j < batch; ++j) {
    Scalar s = 0;
    for (Eigen::Index i = 0; i < dim; ++i) {
      const Scalar z = (actions(i, j) - mean(i, j)) * std::exp(-log_std[i]);
      s += z * z;
    }
    out[j] = constant - Scalar(0.5) * s;
  }
}

template <typename Scalar>
Scalar DiagGaussian<Scalar>::entropy(const Eigen::Ref<const Vec>& log_std) {
  return log_std.sum() + static_cast<Scalar>(0.5 * (1.0 + kLog2Pi) * static_cast<double>(log_std.size()));
}

template <typename Scalar>
void DiagGaussian<Scalar>::logProbGradient(const Eigen::Ref<const Mat>& mean,
                                           const Eigen::Ref<const Vec>& log_std,
                                           const Eigen::Ref<const Mat>& actions,
                                           const Eigen::Ref<const Row>& d_log_prob, Mat& d_mean,
                                           Eigen::Ref<Vec> d_log_std) {
  const Eigen::Index dim = mean.rows(), batch = mean.cols();
  d_mean.resize(dim, batch);
  for (Eigen::Index i = 0; i < dim; ++i) {
    const Scalar inv_var = std::exp(Scalar(-2) * log_std[i]);
    Scalar g_std = 0;
    for (Eigen::Index j = 0; j < batch; ++j) {
      const Scalar diff = actions(i, j) - mean(i, j);
      d_mean(i, j) = d_log_prob[j] * diff * inv_var;
      g_std += d_log_prob[j] * (diff * diff * inv_var - Scalar(1));
    }
    d_log_std[i] += g_std;
  }
}

template <typename Scalar>
void DiagGaussian<Scalar>::sample(const Eigen::Ref<const Vec>& mean, const Eigen::Ref<const Vec>& log_std,
                                  Rng& rng, Eigen::Ref<Vec> out) {
  for (Eigen::Index i = 0; i < mean.size(); ++i) {
    out[i] = mean[i] + std::exp(log_std[i]) * static_cast<Scalar>(standardNormal(rng));
  }
}

template <typename Scalar>
void Categorical<Scalar>::logProb(const Eigen::Ref<const Mat>& logits, const Eigen::Ref<const Row>& actions,
                                  Eigen::Ref<Row> out) {
  const Eigen::Index k = logits.rows();
  for (Eigen::Index j = 0; j < logits.cols(); ++j) {
    const int a = static_cast<int>(actions[j]);
    if (a < 0 || a >= k) throw std::out_of_range("Categorical::logProb: action index out of range");
    const Scalar m = logits.col(j).maxCoeff();
    const Scalar lse = m + std::log((logits.col(j).array() - m).exp().sum());
    out[j] = logits(a, j) - lse;
  }
}

template <typename Scalar>
void Categorical<Scalar>::entropy(const Eigen::Ref<const Mat>& logits, Eigen::Ref<Row> out) {
  for (Eigen::Index j = 0; j < logits.cols(); ++j) {
    const Scalar m = logits.col(j).maxCoeff();
    const auto shifted = (logits.col(j).array() - m).eval();
    const Scalar z = shifted.exp().sum();
    const auto log_p = (shifted - std::log(z)).eval();
    out[j] = -(log_p.exp() * log_p).sum();
  }
}

template <typename Scalar>
void Categorical<Scalar>::gradient(const Eigen::Ref<const Mat>& logits, const Eigen::Ref<const Row>& actions,
                                   const Eigen::Ref<const Row>& d_log_prob,
                                   const Eigen::Ref<const Row>& d_entropy, Mat& d_logits) {
  const Eigen::Index k = logits.rows();
  d_logits.resize(k, logits.cols());
  for (Eigen::Index j = 0; j < logits.cols(); ++j) {
    const Scalar m = logits.col(j).maxCoeff();
    const auto shifted = (logits.col(j).array() - m).eval();
    const auto log_p = (shifted - std::log(shifted.exp().sum())).eval();
    const auto p = log_p.exp().eval();
    const Scalar h = -(p * log_p).sum();
    // dlogp_a/dz = onehot(a) - p;  dH/dz = -p (log p + H)
    d_logits.col(j) = (-d_log_prob[j] * p - d_entropy[j] * p * (log_p + h)).matrix();
    const int a = static_cast<int>(actions[j]);
    if (a < 0 || a >= k) throw std::out_of_range("Categorical::gradient: action index out of range");
    d_logits(a, j) += d_log_prob[j];
  }
}

template <typename Scalar>
int Categorical<Scalar>::sample(const Eigen::Ref<const Vec>& logits, Rng& rng) {
  const Scalar m = logits.maxCoeff();
  const auto e = (logits.array() - m).exp().eval();
  const double u = uniform01(rng) * static_cast<double>(e.sum());
  double c = 0.0;
  for (Eigen::Index i = 0; i < logits.size(); ++i) {
    c += static_cast<double>(e[i]);
    if (u < c) return static_cast<int>(i);
  }
  return static_cast<int>(logits.size() - 1);
}

template <typename Scalar>
int Categorical<Scalar>::mode(const Eigen::Ref<const Vec>& logits) {
  Eigen::Index i = 0;
  logits.maxCoeff(&i);
  return static_cast<int>(i);
}

template struct DiagGaussian<float>;
template struct DiagGaussian<double>;
template struct Categorical<float>;
template struct Categorical<double>;

}  // namespace rcbc::nn
