// Short learning test: RCBC on InvertedPendulum from the shipped demonstration
// (test/data/inverted_pendulum_demo.txt = bags/inverted_pendulum_demo.bag as text) learns to
// hold the cart near x = +0.5, which the reward never mentions, within a step budget.
// Settings: config/experiments/inverted_pendulum.yaml's (common + rcbc), one seed.
// The full experiment (5 methods x 2 demonstrations x 5 seeds) is rcbc_experiment's, not a test.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "pendulum_demo_fixture.h"
#include "rcbc/envs/mujoco_pendulum.h"
#include "rcbc/rl/trainer.h"
#include "rcbc/rl/trainer_options.h"

namespace {

const char* kDemo = RCBC_SOURCE_DIR "/test/data/inverted_pendulum_demo.txt";

rcbc::rl::TrainerConfig experimentConfig(const char* algorithm, std::uint64_t seed) {
  return rcbc::test::invertedPendulumExperimentConfig(algorithm, seed);
}

// Mean distance to the target over deterministic episodes of the current policy.
double evalDistance(rcbc::rl::Trainer& trainer, rcbc::envs::Env& env, std::uint64_t seed, double* ret) {
  const auto e = trainer.evaluate(env, 2, seed, 1000);
  double d = 0;
  for (const auto& m : e.metric_means) d += m[1];
  *ret = e.meanReturn();
  return d / e.metric_means.size();
}

}  // namespace

TEST(PendulumLearning, DemonstrationFixtureHoldsTheTarget) {
  const auto demo = rcbc::test::readDemoText(kDemo);
  ASSERT_EQ(demo.observationSize(), 4);
  ASSERT_EQ(demo.actionSize(), 1);
  EXPECT_EQ(demo.numEpisodes(), 1);
  EXPECT_GE(demo.size(), 950);  // satisfies return >= 0.95 * 1000
  double sum = 0;
  for (int i = 0; i < demo.size(); ++i) sum += std::abs(demo.observations()(0, i) - 0.5);
  EXPECT_LT(sum / demo.size(), 0.1);
}

// Budget calibrated on the experiment's runs (same config and trainer seed => the same
// training run; evaluation every iteration): first iteration with evaluated distance < 0.1,
// clean demo, seeds 1-5: 19, 11, 9, 15, 12; noisy: 11, 11, 11, 13, 9. Seed 1 is the worst seen;
// the budget (24 iterations, 49k env steps) leaves 5 iterations of margin above it.
TEST(PendulumLearning, RcbcReachesTheTargetWithinBudget) {
  constexpr int kBudgetIterations = 24;
  const auto demo = rcbc::test::readDemoText(kDemo);
  rcbc::envs::InvertedPendulumEnv env, eval_env;
  rcbc::rl::Trainer trainer(env, experimentConfig("rcbc", 1), &demo);
  double distance = NAN, ret = NAN;
  int reached = 0;
  for (int it = 1; it <= kBudgetIterations && !reached; ++it) {
    trainer.iterate();
    distance = evalDistance(trainer, eval_env, 77, &ret);
    if (distance < 0.1) reached = it;
  }
  std::cout << "RCBC seed 1: evaluated distance " << distance << " (return " << ret << ") at iteration "
            << reached << " of " << kBudgetIterations << "\n";
  EXPECT_GT(reached, 0) << "after " << kBudgetIterations << " iterations: distance " << distance
                        << ", return " << ret;
}
