// RCBC on the 5-cell corridor: demonstrations go left (+0.5), the larger reward is on the
// right (+1, r_max = 1). With alpha = 0.4 the demonstrations meet the bound, lambda falls to 0
// and the policy clones them; with alpha = 0.8 they violate it, lambda rises and the policy
// goes right. Budgets calibrated over seeds 1-5 (build with -DRCBC_SEED_OFFSET=k to re-run).
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <string>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/trainer.h"
#include "rl_test_envs.h"
#include "seed_offset.h"

using rcbc::rl::MultiplierKind;
using rcbc::rl::Trainer;
using rcbc::rl::TrainerConfig;
using rcbc::test::CorridorEnv;

namespace {

// Seeds 1-5 all separate the ends from 8 iterations on (not at 2 or 4): twice that.
constexpr int kBlendIterations = 16;

TrainerConfig rcbcConfig(double alpha, MultiplierKind kind, std::uint64_t seed) {
  TrainerConfig cfg;
  cfg.algorithm = "rcbc";
  cfg.seed = seed + RCBC_SEED_OFFSET;
  cfg.ppo.steps_per_iteration = 256;
  cfg.ppo.epochs = 4;
  cfg.rcbc.alpha = alpha;
  cfg.rcbc.r_max = 1.0;
  cfg.rcbc.multiplier = kind;
  cfg.rcbc.lagrange.initial = 1.0;
  cfg.rcbc.lagrange.learning_rate = 0.5;
  return cfg;
}

// One policy for alpha 0.4 and 0.8 (the multiplier bins).
TrainerConfig conditionedConfig(MultiplierKind kind, std::uint64_t seed) {
  TrainerConfig cfg = rcbcConfig(0.4, kind, seed);
  cfg.policy.alpha_conditioned = true;
  cfg.rcbc.alpha_samples = {0.4, 0.8};
  return cfg;
}

int greedyEnd(Trainer& t, rcbc::envs::Env& env) { return t.evaluate(env, 1, 7).paths.at(0).back(); }

}  // namespace

TEST(RcbcCorridorTest, GlobalLambdaClonesDemonstrationsWhenTheyMeetTheBound) {
  // Seen: lambda 0 from iteration ~8 on, C about +0.1, greedy path 2 1 0 on every seed.
  CorridorEnv env;
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  Trainer t(env, rcbcConfig(0.4, MultiplierKind::Global, 1), &demos);
  rcbc::rl::IterationStats s;
  for (int i = 0; i < 20; ++i) s = t.iterate();
  EXPECT_EQ(t.multiplier().value(), 0.0);
  EXPECT_GT(s.constraint, 0.0);
  EXPECT_NEAR(s.threshold, 0.4, 1e-12);
  EXPECT_LT(s.bc_loss, 0.1);
  EXPECT_EQ(greedyEnd(t, env), 0);
}

TEST(RcbcCorridorTest, GlobalLambdaRisesAndPolicyMeetsTheBoundWhenDemonstrationsDoNot) {
  // Seen: lambda 1.1-1.2 after 5 iterations, mean return 0.79-0.89 after 30, greedy path 2 3 4.
  CorridorEnv env;
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  Trainer t(env, rcbcConfig(0.8, MultiplierKind::Global, 2), &demos);
  double max_lambda = 0.0;
  rcbc::rl::IterationStats s;
  for (int i = 0; i < 30; ++i) {
    s = t.iterate();
    max_lambda = std::max(max_lambda, s.lambda);
  }
  EXPECT_GT(max_lambda, 1.05);  // rose above its initial value while violated
  EXPECT_GT(s.mean_episode_return, 0.7);
  EXPECT_EQ(greedyEnd(t, env), 4);
}

TEST(RcbcCorridorTest, TabularLambdaFollowsPerStateConstraint) {
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  {
    CorridorEnv env;
    Trainer t(env, rcbcConfig(0.4, MultiplierKind::Tabular, 3), &demos);
    for (int i = 0; i < 20; ++i) t.iterate();
    // Every visited cell leads to episodes meeting the bound: lambda 0; the end cells are
    // never a state acted from, so they keep the initial value.
    EXPECT_EQ(t.multiplier().value(1), 0.0);
    EXPECT_EQ(t.multiplier().value(2), 0.0);
    EXPECT_EQ(t.multiplier().value(0), 1.0);
    EXPECT_EQ(greedyEnd(t, env), 0);
    EXPECT_EQ(t.lambdaAt(CorridorEnv::oneHot(2), 2), 0.0);
  }
  {
    CorridorEnv env;
    Trainer t(env, rcbcConfig(0.8, MultiplierKind::Tabular, 3), &demos);
    for (int i = 0; i < 20; ++i) t.iterate();
    // Episodes through cell 1 mostly end on the left (0.5 < 0.8): violated there;
    // episodes through cell 3 mostly end on the right (1 >= 0.8): holds there. Seen 3.5-5.2 and 0.
    EXPECT_GT(t.multiplier().value(1), 2.0);
    EXPECT_EQ(t.multiplier().value(3), 0.0);
  }
}

TEST(RcbcCorridorTest, NetworkLambdaFallsWhereTheBoundHolds) {
  CorridorEnv env;
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  TrainerConfig cfg = rcbcConfig(0.4, MultiplierKind::Network, 4);
  cfg.rcbc.multiplier_learning_rate = 0.05;
  Trainer t(env, cfg, &demos);
  const double before = t.lambdaAt(CorridorEnv::oneHot(2), 2);
  EXPECT_NEAR(before, 1.0, 0.05);  // initialised at the configured initial lambda
  for (int i = 0; i < 20; ++i) t.iterate();
  EXPECT_LT(t.lambdaAt(CorridorEnv::oneHot(2), 2), 0.3);
  EXPECT_EQ(greedyEnd(t, env), 0);
}

TEST(RcbcCorridorTest, AlphaChangeTakesEffectBetweenIterations) {
  CorridorEnv env;
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  Trainer t(env, rcbcConfig(0.4, MultiplierKind::Global, 5), &demos);
  for (int i = 0; i < 15; ++i) t.iterate();
  EXPECT_EQ(greedyEnd(t, env), 0);
  t.setAlpha(0.8);
  const auto s = t.iterate();
  EXPECT_DOUBLE_EQ(s.alpha, 0.8);
  EXPECT_NEAR(s.threshold, 0.8, 1e-12);
  EXPECT_LT(s.constraint, 0.0);  // the cloned behaviour (0.5) violates the new bound
  EXPECT_GT(t.multiplier().value(), 0.0);
  for (int i = 0; i < 40; ++i) t.iterate();
  EXPECT_EQ(greedyEnd(t, env), 4);
}

TEST(RcbcCorridorTest, ModelCorrectionFromCheckpoint) {
  // A PPO model goes right; RCBC with Eq. 7 (R_hat = alpha Q_old) and left demonstrations.
  CorridorEnv env;
  TrainerConfig ppo_cfg;
  ppo_cfg.seed = 6 + RCBC_SEED_OFFSET;
  ppo_cfg.ppo.steps_per_iteration = 256;
  ppo_cfg.ppo.epochs = 4;
  Trainer ppo(env, ppo_cfg);
  for (int i = 0; i < 15; ++i) ppo.iterate();
  ASSERT_EQ(greedyEnd(ppo, env), 4);
  const std::string path = ::testing::TempDir() + "rcbc_correction_source.ckpt";
  ppo.save(path);

  const auto demos = rcbc::test::corridorLeftDemonstrations();
  TrainerConfig cfg = rcbcConfig(0.4, MultiplierKind::Global, 6);
  cfg.rcbc.correction_checkpoint = path;
  CorridorEnv env2;
  Trainer t(env2, cfg, &demos);
  EXPECT_EQ(t.policy().parameters(), ppo.policy().parameters());  // starts from the old model
  rcbc::rl::IterationStats s = t.iterate();
  // Threshold: alpha * mean Q_old over visited pairs, Q_old about 1 * gamma^k on the way right.
  EXPECT_GT(s.threshold, 0.2);
  EXPECT_LT(s.threshold, 0.45);
  for (int i = 0; i < 25; ++i) s = t.iterate();
  // Going left still earns 0.5 >= 0.4 Q_old: the bound holds, lambda falls, the policy clones.
  EXPECT_EQ(t.multiplier().value(), 0.0);
  EXPECT_EQ(greedyEnd(t, env2), 0);

  cfg.rcbc.correction_checkpoint = path + ".missing";
  EXPECT_THROW(Trainer(env2, cfg, &demos), std::runtime_error);
  std::remove(path.c_str());
}

TEST(RcbcCorridorTest, AlphaConditionedPolicyCoversSeveralThresholds) {
  // Seen over seeds 1-5 after 30 iterations: lambda(0.4) = 0, lambda(0.8) = 2.0-3.3, greedy
  // path left at alpha 0.4 and right at alpha 0.8 on every seed.
  CorridorEnv env;
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  TrainerConfig cfg = conditionedConfig(MultiplierKind::Global, 1);
  Trainer t(env, cfg, &demos);
  for (int i = 0; i < 30; ++i) t.iterate();
  EXPECT_EQ(t.multiplier().numStates(), 2);
  EXPECT_EQ(t.multiplier().value(0), 0.0);
  EXPECT_GT(t.multiplier().value(1), 0.0);
  EXPECT_EQ(t.lambdaPerAlpha(), (std::vector<double>{t.multiplier().value(0), t.multiplier().value(1)}));
  t.setAlpha(0.4);
  EXPECT_EQ(greedyEnd(t, env), 0);
  EXPECT_EQ(t.lambdaAt(CorridorEnv::oneHot(2), 2), t.multiplier().value(0));
  t.setAlpha(0.8);
  EXPECT_EQ(greedyEnd(t, env), 4);

  // The deployed policy switches behaviour with setAlpha alone (what policy_node does).
  const std::string path = ::testing::TempDir() + "rcbc_alpha_conditioned.ckpt";
  t.save(path);
  const auto cp = rcbc::nn::Checkpoint::load(path);
  EXPECT_EQ(cp.meta("alpha_conditioned"), "true");
  EXPECT_EQ(cp.meta("alpha_samples"), "0.400000,0.800000");
  rcbc::rl::Policy policy = rcbc::rl::Policy::load(cp);
  policy.setAlpha(0.4);
  EXPECT_EQ(policy.actDeterministic(CorridorEnv::oneHot(2))[0], 0.0);
  policy.setAlpha(0.8);
  EXPECT_EQ(policy.actDeterministic(CorridorEnv::oneHot(2))[0], 1.0);
  std::remove(path.c_str());

  TrainerConfig bad = cfg;
  bad.policy.alpha_conditioned = false;
  EXPECT_THROW(Trainer(env, bad, &demos), std::invalid_argument);
}

TEST(RcbcCorridorTest, AlphaBlendTrainsEachEndInItsOwnHead) {
  // The two-head actor (policy.alpha_blend) trained from scratch on alpha 0 and 1: alpha 0's
  // threshold (0) is met by the demonstrations, alpha 1's (r_max) is not: greedy left at alpha 0,
  // right at alpha 1, lambda 0 / 2.3 after 16 iterations on each of seeds 1-5.
  CorridorEnv env;
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  for (std::uint64_t seed : {1, 2, 3, 4, 5}) {
    TrainerConfig cfg = conditionedConfig(MultiplierKind::Global, seed);
    cfg.policy.alpha_blend = true;
    cfg.rcbc.alpha = 0.0;
    cfg.rcbc.alpha_samples = {0.0, 1.0};
    Trainer t(env, cfg, &demos);
    for (int i = 0; i < kBlendIterations; ++i) t.iterate();
    t.setAlpha(0.0);
    const int left = greedyEnd(t, env);
    t.setAlpha(1.0);
    const int right = greedyEnd(t, env);
    std::printf("seed %d: lambda %.2f / %.2f, greedy end %d at alpha 0, %d at alpha 1\n",
                static_cast<int>(seed), t.multiplier().value(0), t.multiplier().value(1), left, right);
    EXPECT_EQ(left, 0) << "seed " << seed;
    EXPECT_EQ(right, 4) << "seed " << seed;
    EXPECT_TRUE(t.policy().config().alpha_blend);
  }
}

TEST(RcbcCorridorTest, CorrectedBlendTrainsTheMiddleAndLeavesTheEnds) {
  // The plain blend of the test above, then a corrected blend started from it and trained at
  // alpha 0.5 only: the two heads and the normaliser stay bit-exact (so alpha 0 and 1 act as
  // before), the correction and the critic train.
  CorridorEnv env;
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  TrainerConfig cfg = conditionedConfig(MultiplierKind::Global, 1);
  cfg.policy.alpha_blend = true;
  cfg.rcbc.alpha = 0.0;
  cfg.rcbc.alpha_samples = {0.0, 1.0};
  Trainer ends(env, cfg, &demos);
  for (int i = 0; i < kBlendIterations; ++i) ends.iterate();
  const std::string path = "/tmp/rcbc_corridor_corrected_start_" + std::to_string(::getpid()) + ".ckpt";
  ends.save(path);

  cfg.policy.alpha_blend_correction.assign(ends.policy().actor().outputSize(), 1.0);
  cfg.rcbc.alpha_samples = {0.5};
  cfg.start_checkpoint = path;
  Trainer middle(env, cfg, &demos);
  std::remove(path.c_str());
  const Eigen::VectorXf start = middle.policy().parameters();
  const Eigen::VectorXd start_mean = middle.policy().normalizer().mean();
  const int frozen = middle.policy().frozenParameters();
  ASSERT_EQ(frozen, ends.policy().actor().numParameters());
  for (int i = 0; i < 4; ++i) middle.iterate();
  const Eigen::VectorXf& now = middle.policy().parameters();
  EXPECT_EQ(now.head(frozen), start.head(frozen));
  EXPECT_EQ(middle.policy().normalizer().mean(), start_mean);
  const int c = middle.policy().actor().correctionOffset(),
            n = middle.policy().actor().correction().numParameters();
  EXPECT_GT((now.segment(c, n) - start.segment(c, n)).norm(), 0.0f);
  const int critic = middle.policy().criticOffset();
  EXPECT_GT((now.tail(now.size() - critic) - start.tail(now.size() - critic)).norm(), 0.0f);
  for (double a : {0.0, 1.0}) {
    ends.setAlpha(a);
    middle.setAlpha(a);
    EXPECT_EQ(greedyEnd(middle, env), greedyEnd(ends, env)) << "alpha " << a;
  }
  // Its checkpoint lists the ends beside the trained middle (policy_node accepts that range).
  middle.save(path);
  EXPECT_EQ(rcbc::nn::Checkpoint::load(path).meta("alpha_samples"), "0.000000,0.500000,1.000000");
  std::remove(path.c_str());
}

TEST(RcbcCorridorTest, LambdaPerAlphaIsTheMeanOfEachAlphasTable) {
  // What trainer_node's progress line shows: one value per listed alpha, in list order; a
  // tabular multiplier keeps one table per alpha, laid out alpha-major.
  CorridorEnv env;
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  TrainerConfig cfg = conditionedConfig(MultiplierKind::Tabular, 1);
  Trainer t(env, cfg, &demos);
  for (int i = 0; i < 5; ++i) t.iterate();
  const int cells = t.multiplier().numStates() / 2;
  ASSERT_GT(cells, 1);
  std::vector<double> expected(2, 0.0);
  for (int k = 0; k < 2; ++k) {
    for (int s = 0; s < cells; ++s) expected[k] += t.multiplier().value(k * cells + s) / cells;
  }
  const std::vector<double> lambdas = t.lambdaPerAlpha();
  ASSERT_EQ(lambdas.size(), 2u);
  EXPECT_DOUBLE_EQ(lambdas[0], expected[0]);
  EXPECT_DOUBLE_EQ(lambdas[1], expected[1]);
  EXPECT_NE(lambdas[0], lambdas[1]);  // each alpha's tables were updated by its own episodes

  Trainer fixed(env, rcbcConfig(0.4, MultiplierKind::Tabular, 1), &demos);
  EXPECT_TRUE(fixed.lambdaPerAlpha().empty());
}

TEST(RcbcCorridorTest, AlphaUniformDrawsEveryAlphaOfTheRange) {
  // The reported threshold is the mean of the finished episodes' own thresholds. Drawn from the
  // list {0.4, 0.8} it is 0.4 + 0.4 j / n for n episodes; drawn uniformly from [0.4, 0.8] it is
  // off that grid. The multiplier keeps one bin per list entry either way, and the uniformly
  // trained policy still keeps left at 0.4 and goes right at 0.8 (seen over seeds 1-5: right at
  // 0.8 from iteration 45 on every seed, 30 on one; lambda(0.4) = 0 throughout).
  CorridorEnv env;
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  const auto offGrid = [](const rcbc::rl::IterationStats& s) {
    const double j = (s.threshold - 0.4) / 0.4 * s.episodes;
    return std::abs(j - std::round(j));
  };
  for (bool uniform : {false, true}) {
    TrainerConfig cfg = conditionedConfig(MultiplierKind::Global, 1);
    cfg.rcbc.alpha_uniform = uniform;
    Trainer t(env, cfg, &demos);
    double largest_off_grid = 0.0;
    for (int i = 0; i < 60; ++i) {
      const auto s = t.iterate();
      ASSERT_GT(s.episodes, 0);
      EXPECT_GE(s.threshold, 0.4 - 1e-12);
      EXPECT_LE(s.threshold, 0.8 + 1e-12);
      largest_off_grid = std::max(largest_off_grid, offGrid(s));
    }
    EXPECT_EQ(t.multiplier().numStates(), 2);
    if (uniform) {
      EXPECT_GT(largest_off_grid, 1e-3);
      t.setAlpha(0.4);
      EXPECT_EQ(greedyEnd(t, env), 0);
      t.setAlpha(0.8);
      EXPECT_EQ(greedyEnd(t, env), 4);
      const std::string path = ::testing::TempDir() + "rcbc_alpha_uniform.ckpt";
      t.save(path);
      EXPECT_EQ(rcbc::nn::Checkpoint::load(path).meta("alpha_sampling"), "uniform");
      std::remove(path.c_str());
    } else {
      EXPECT_LT(largest_off_grid, 1e-9);
    }
  }
  TrainerConfig bad = rcbcConfig(0.4, MultiplierKind::Global, 1);
  bad.rcbc.alpha_uniform = true;  // without a list there is no range
  EXPECT_THROW(Trainer(env, bad, &demos), std::invalid_argument);
}
