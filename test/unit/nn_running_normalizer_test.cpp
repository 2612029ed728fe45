#include <gtest/gtest.h>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/nn/distributions.h"
#include "rcbc/nn/running_normalizer.h"

TEST(RunningNormalizerTest, MatchesDirectMeanAndVariance) {
  rcbc::Rng rng(21);
  const int dim = 3, n = 1000;
  Eigen::MatrixXd data(dim, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < dim; ++i) data(i, j) = (i + 1) * 3.0 * rcbc::nn::standardNormal(rng) + 10.0 * i;
  // Mixed single updates, a batch update and a merge of a separate normaliser.
  rcbc::nn::RunningNormalizer a(dim), b(dim);
  for (int j = 0; j < 300; ++j) a.update(data.col(j));
  a.updateBatch(data.middleCols(300, 400));
  b.updateBatch(data.rightCols(300));
  a.merge(b);
  const Eigen::VectorXd mean = data.rowwise().mean();
  const Eigen::VectorXd var = (data.colwise() - mean).array().square().rowwise().mean();
  EXPECT_DOUBLE_EQ(a.count(), n);
  EXPECT_LT((a.mean() - mean).norm(), 1e-9);
  EXPECT_LT((a.variance() - var).norm() / var.norm(), 1e-12);

  Eigen::MatrixXf out(dim, 1);
  Eigen::VectorXd x(dim);
  x << 1.0, 200.0, 20.0;
  a.normalize(x, out);
  EXPECT_NEAR(out(0, 0), (1.0 - mean[0]) / std::sqrt(var[0] + 1e-8), 1e-5);
  EXPECT_FLOAT_EQ(out(1, 0), 10.0f);  // clipped
}

TEST(RunningNormalizerTest, IdentityBeforeDataAndCheckpointRoundTrip) {
  rcbc::nn::RunningNormalizer n(2, 5.0);
  Eigen::MatrixXd x(2, 1);
  x << 0.5, -3.0;
  Eigen::MatrixXd out(2, 1);
  n.normalize(x, out);
  EXPECT_NEAR(out(0, 0), 0.5, 1e-7);
  EXPECT_NEAR(out(1, 0), -3.0, 1e-7);
  n.update(Eigen::Vector2d(1.0, 2.0));
  n.update(Eigen::Vector2d(3.0, -2.0));
  rcbc::nn::Checkpoint cp;
  n.save(cp, "norm/");
  const auto m = rcbc::nn::RunningNormalizer::load(cp, "norm/");
  EXPECT_EQ(m.mean(), n.mean());
  EXPECT_EQ(m.variance(), n.variance());
  EXPECT_EQ(m.clip(), 5.0);
  EXPECT_THROW(n.update(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}
