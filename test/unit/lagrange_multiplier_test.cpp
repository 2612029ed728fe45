#include <gtest/gtest.h>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/lagrange_multiplier.h"

using rcbc::rl::LagrangeConfig;
using rcbc::rl::LagrangeMultiplier;
using rcbc::rl::MultiplierUpdate;

TEST(LagrangeMultiplierTest, GlobalRisesWhileViolatedAndReturnsToZero) {
  LagrangeConfig cfg;
  cfg.initial = 0.5;
  cfg.learning_rate = 0.1;
  LagrangeMultiplier l(1, cfg);
  double prev = l.value();
  for (int i = 0; i < 10; ++i) {
    l.update(-0.3);  // violated
    EXPECT_GT(l.value(), prev);
    prev = l.value();
  }
  EXPECT_NEAR(l.value(), 0.5 + 10 * 0.03, 1e-12);
  for (int i = 0; i < 100; ++i) {
    l.update(0.2);  // holds
    EXPECT_LE(l.value(), prev);
    EXPECT_GE(l.value(), 0.0);
    prev = l.value();
  }
  EXPECT_EQ(l.value(), 0.0);  // floored, not negative
  l.update(std::nan(""));     // no estimate: unchanged
  EXPECT_EQ(l.value(), 0.0);
}

TEST(LagrangeMultiplierTest, TabularStatesAreIndependent) {
  LagrangeConfig cfg;
  cfg.initial = 1.0;
  cfg.learning_rate = 0.25;
  LagrangeMultiplier l(3, cfg);
  for (int i = 0; i < 20; ++i) l.update({-1.0, 1.0, 0.0}, {4, 2, 0});
  EXPECT_NEAR(l.value(0), 1.0 + 20 * 0.25, 1e-12);  // violated: rises
  EXPECT_EQ(l.value(1), 0.0);                       // holds: back to 0
  EXPECT_EQ(l.value(2), 1.0);                       // not visited: unchanged
  EXPECT_NEAR(l.mean(), (6.0 + 0.0 + 1.0) / 3, 1e-12);
  for (int i = 0; i < 60; ++i) l.update({0.5, 0.5, 0.5}, {1, 1, 1});
  EXPECT_EQ(l.value(0), 0.0);
  EXPECT_EQ(l.value(2), 0.0);
  EXPECT_THROW(l.value(3), std::out_of_range);
  EXPECT_THROW(l.update(std::vector<double>{1.0}, std::vector<int>{1}), std::invalid_argument);
}

TEST(LagrangeMultiplierTest, PidRisesWhileViolatedAndReturnsToZero) {
  LagrangeConfig cfg;
  cfg.update = MultiplierUpdate::Pid;
  cfg.initial = 0.0;
  cfg.kp = 0.5;
  cfg.ki = 0.1;
  cfg.kd = 0.2;
  LagrangeMultiplier l(1, cfg);
  l.update(-1.0);
  // P 0.5 + I 0.1 + D 0.2 * (1 - 0)
  EXPECT_NEAR(l.value(), 0.8, 1e-12);
  double prev = l.value();
  for (int i = 0; i < 5; ++i) {
    l.update(-1.0);
    EXPECT_GE(l.value(), prev - 0.2 - 1e-12);  // only the one-off D term can drop out
    prev = l.value();
  }
  EXPECT_NEAR(l.value(), 0.5 + 0.6, 1e-12);  // P + I (6 steps of 0.1)
  for (int i = 0; i < 30; ++i) l.update(0.5);
  EXPECT_EQ(l.value(), 0.0);
}

TEST(LagrangeMultiplierTest, CheckpointRoundTrip) {
  LagrangeConfig cfg;
  LagrangeMultiplier l(4, cfg);
  l.update({-1.0, 0.3, 0.0, 2.0}, {1, 1, 0, 1});
  rcbc::nn::Checkpoint cp;
  l.save(cp, "m/");
  LagrangeMultiplier k(4, cfg);
  k.load(cp, "m/");
  EXPECT_EQ(k.values(), l.values());
  LagrangeMultiplier wrong(2, cfg);
  EXPECT_THROW(wrong.load(cp, "m/"), std::runtime_error);
  EXPECT_THROW(rcbc::rl::multiplierUpdateFromString("adam"), std::invalid_argument);
}
