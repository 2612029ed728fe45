#pragma once
// Policy heads as stateless functions over column batches (features x batch), templated on
// Scalar (float for training, double for gradient checks). Gradients are returned explicitly
// so a loss can chain them into Mlp::backward.
#include <Eigen/Core>

#include "rcbc/common/random.h"
#include "rcbc/nn/mlp.h"

namespace rcbc::nn {

// Standard normal from the engine's raw bits (Box-Muller): identical on every standard library.
double standardNormal(Rng& rng);
// Uniform in [0, 1) from the top 53 bits.
double uniform01(Rng& rng);

// Diagonal Gaussian with a state-independent log-std: a ~ N(mean, diag(exp(2 log_std))).
template <typename Scalar>
struct DiagGaussian {
  using Mat = Matrix<Scalar>;
  using Vec = Vector<Scalar>;
  using Row = RowVector<Scalar>;

  // out[j] = log N(actions.col(j) | mean.col(j), exp(log_std)), summed over dimensions.
  static void logProb(const Eigen::Ref<const Mat>& mean, const Eigen::Ref<const Vec>& log_std,
                      const Eigen::Ref<const Mat>& actions, Eigen::Ref<Row> out);
  // Entropy (same for every state): sum(log_std) + dim/2 * (1 + log 2 pi). dH/dlog_std = 1.
  static Scalar entropy(const Eigen::Ref<const Vec>& log_std);
  // Given g[j] = dL/dlogp[j]: d_mean = g * dlogp/dmean (overwritten, dim x batch) and
  // d_log_std += sum_j g[j] * dlogp[j]/dlog_std.
  static void logProbGradient(const Eigen::Ref<const Mat>& mean, const Eigen::Ref<const Vec>& log_std,
                              const Eigen::Ref<const Mat>& actions, const Eigen::Ref<const Row>& d_log_prob,
                              Mat& d_mean, Eigen::Ref<Vec> d_log_std);
  static void sample(const Eigen::Ref<const Vec>& mean, const Eigen::Ref<const Vec>& log_std, Rng& rng,
                     Eigen::Ref<Vec> out);
  // The mode is the mean.
};

// Categorical over K actions from unnormalised logits (K x batch); actions are indices stored
// as Scalar in a 1 x batch row.
template <typename Scalar>
struct Categorical {
  using Mat = Matrix<Scalar>;
  using Vec = Vector<Scalar>;
  using Row = RowVector<Scalar>;

  static void logProb(const Eigen::Ref<const Mat>& logits, const Eigen::Ref<const Row>& actions,
                      Eigen::Ref<Row> out);
  static void entropy(const Eigen::Ref<const Mat>& logits, Eigen::Ref<Row> out);
  // d_logits = d/dlogits sum_j (d_log_prob[j] * logp[j] + d_entropy[j] * H[j]) (overwritten).
  static void gradient(const Eigen::Ref<const Mat>& logits, const Eigen::Ref<const Row>& actions,
                       const Eigen::Ref<const Row>& d_log_prob, const Eigen::Ref<const Row>& d_entropy,
                       Mat& d_logits);
  static int sample(const Eigen::Ref<const Vec>& logits, Rng& rng);
  static int mode(const Eigen::Ref<const Vec>& logits);  // argmax (first on ties)
};

extern template struct DiagGaussian<float>;
extern template struct DiagGaussian<double>;
extern template struct Categorical<float>;
extern template struct Categorical<double>;

}  // namespace rcbc::nn
