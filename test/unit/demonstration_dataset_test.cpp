#include "rcbc/data/demonstration_dataset.h"

#include <gtest/gtest.h>

#include <set>

using rcbc::data::DemonstrationDataset;

namespace {
DemonstrationDataset makeDataset(int n) {
  DemonstrationDataset d(2, 1);
  for (int i = 0; i < n; ++i) {
    d.add(Eigen::Vector2d(i, -i), Eigen::VectorXd::Constant(1, 0.1 * (i + 1)), 1.0, i % 10 == 9);
  }
  return d;
}
}  // namespace

TEST(DemonstrationDataset, StoresPairsAndEpisodes) {
  const auto d = makeDataset(25);
  EXPECT_EQ(d.size(), 25);
  EXPECT_EQ(d.observations().cols(), 25);
  EXPECT_DOUBLE_EQ(d.observations()(1, 24), -24.0);
  EXPECT_EQ(d.episodeStarts(), (std::vector<int>{0, 10, 20}));
}

TEST(DemonstrationDataset, RejectsWrongSizes) {
  DemonstrationDataset d(2, 1);
  EXPECT_THROW(d.add(Eigen::Vector3d::Zero(), Eigen::VectorXd::Zero(1), 0, false), std::invalid_argument);
}

TEST(DemonstrationDataset, NegatesExactlyTheChosenDistinctPairs) {
  const auto d = makeDataset(100);
  std::vector<int> chosen;
  const auto noisy = d.withNegatedActions(50, 7, &chosen);
  const std::set<int> unique(chosen.begin(), chosen.end());
  ASSERT_EQ(unique.size(), 50u);
  for (int i = 0; i < d.size(); ++i) {
    const double expected = unique.count(i) ? -d.actions()(0, i) : d.actions()(0, i);
    EXPECT_DOUBLE_EQ(noisy.actions()(0, i), expected) << i;
  }
  // Same seed, same pairs; another seed, other pairs.
  std::vector<int> again, other;
  d.withNegatedActions(50, 7, &again);
  d.withNegatedActions(50, 8, &other);
  EXPECT_EQ(chosen, again);
  EXPECT_NE(chosen, other);
  EXPECT_THROW(d.withNegatedActions(101, 1), std::invalid_argument);
}
