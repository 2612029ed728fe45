// GAE against a plain forward-sum implementation, truncation bootstrap included.
#include <gtest/gtest.h>

#include "rcbc/nn/distributions.h"
#include "rcbc/rl/rollout_buffer.h"

namespace {

// A_t = sum_k (gamma lambda)^k delta_{t+k}, summing forward until the episode (or buffer) ends.
Eigen::RowVectorXf plainGae(const Eigen::RowVectorXf& r, const Eigen::RowVectorXf& v,
                            const Eigen::RowVectorXf& nv, const std::vector<std::uint8_t>& ends, double gamma,
                            double lam) {
  const int n = static_cast<int>(r.size());
  Eigen::RowVectorXf adv(n);
  for (int t = 0; t < n; ++t) {
    double sum = 0.0, w = 1.0;
    for (int k = t; k < n; ++k) {
      sum += w * (r[k] + gamma * nv[k] - v[k]);
      if (ends[k]) break;
      w *= gamma * lam;
    }
    adv[t] = static_cast<float>(sum);
  }
  return adv;
}

}  // namespace

TEST(GaeTest, MatchesPlainLoopWithTerminationAndTruncation) {
  rcbc::Rng rng(3);
  const int n = 50;
  Eigen::RowVectorXf r(n), v(n), nv(n);
  std::vector<std::uint8_t> ends(n, 0), terminated(n, 0);
  for (int t = 0; t < n; ++t) {
    r[t] = static_cast<float>(rcbc::nn::standardNormal(rng));
    v[t] = static_cast<float>(rcbc::nn::standardNormal(rng));
  }
  terminated[9] = 1;  // terminal: bootstrap 0
  ends[9] = 1;
  ends[30] = 1;  // truncated: bootstrap from V(final observation) = 2.5
  for (int t = 0; t < n; ++t) nv[t] = t + 1 < n ? v[t + 1] : 0.7f;
  nv[9] = 0.0f;
  nv[30] = 2.5f;
  Eigen::RowVectorXf adv, ret;
  rcbc::rl::computeGae(r, v, nv, ends, 0.99, 0.95, adv, ret);
  const Eigen::RowVectorXf expected = plainGae(r, v, nv, ends, 0.99, 0.95);
  EXPECT_LT((adv - expected).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((ret - (adv + v)).cwiseAbs().maxCoeff(), 1e-6);
  // The truncated step uses the bootstrap value: delta = r + gamma * 2.5 - V.
  EXPECT_NEAR(adv[30], r[30] + 0.99 * 2.5 - v[30], 1e-5);
  EXPECT_NEAR(adv[9], r[9] - v[9], 1e-6);
  // Last step of the buffer bootstraps from next_value.
  EXPECT_NEAR(adv[n - 1], r[n - 1] + 0.99 * 0.7 - v[n - 1], 1e-5);

  // Same through the buffer.
  rcbc::rl::RolloutBuffer buf;
  buf.reset(1, 1, n);
  buf.size = n;
  buf.rewards = r;
  buf.values = v;
  buf.next_values = nv;
  for (int t = 0; t < n; ++t) {
    buf.terminated[t] = terminated[t];
    buf.truncated[t] = ends[t] && !terminated[t];
  }
  buf.computeAdvantages(0.99, 0.95);
  EXPECT_LT((buf.advantages - expected).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(GaeTest, RejectsLengthMismatch) {
  Eigen::RowVectorXf a(3), b(2), adv, ret;
  std::vector<std::uint8_t> ends(3, 0);
  EXPECT_THROW(rcbc::rl::computeGae(a, b, a, ends, 0.9, 0.9, adv, ret), std::invalid_argument);
}
