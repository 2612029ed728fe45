// The threshold base, starting a run from another run's network, the per-alpha deterministic
// estimate and the rule that picks the checkpoint that drives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "rcbc/metrics/smoothness.h"
#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/checkpoint_selection.h"
#include "rcbc/rl/trainer.h"
#include "rl_test_envs.h"
#include "seed_offset.h"

using rcbc::rl::Policy;
using rcbc::rl::Trainer;
using rcbc::rl::TrainerConfig;
using rcbc::test::TargetReachEnv;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TrainerConfig reachConfig(const std::string& algorithm) {
  TrainerConfig cfg;
  cfg.algorithm = algorithm;
  cfg.seed = 3 + RCBC_SEED_OFFSET;
  cfg.ppo.steps_per_iteration = 256;
  cfg.ppo.epochs = 4;
  cfg.rcbc.r_max = 0.0;
  return cfg;
}

std::string tempPath(const char* name) { return (std::string(::testing::TempDir()) + name); }

}  // namespace

TEST(RewardThreshold, BaseZeroIsThePapersAlphaTimesRMax) {
  rcbc::rl::RcbcConfig c;
  c.r_max = 140000.0;
  for (double a : {0.0, 0.2, 0.37, 0.9, 1.0}) EXPECT_EQ(rcbc::rl::rewardThreshold(c, a), a * c.r_max) << a;
  c.r_base = 129900.0;
  EXPECT_DOUBLE_EQ(rcbc::rl::rewardThreshold(c, 0.0), 129900.0);
  EXPECT_DOUBLE_EQ(rcbc::rl::rewardThreshold(c, 1.0), 140000.0);
  EXPECT_DOUBLE_EQ(rcbc::rl::rewardThreshold(c, 0.5), 134950.0);
}

TEST(CheckpointSelection, ReturnsCountUpToTheThresholdAndTiesGoToTheLaterRound) {
  EXPECT_DOUBLE_EQ(rcbc::rl::evaluationScore({10.0, 30.0}, {kInf, kInf}), 20.0);
  EXPECT_DOUBLE_EQ(rcbc::rl::evaluationScore({10.0, 30.0}, {20.0, 20.0}), 15.0);
  EXPECT_THROW(rcbc::rl::evaluationScore({1.0}, {}), std::invalid_argument);
  EXPECT_THROW(rcbc::rl::evaluationScore({}, {}), std::invalid_argument);

  rcbc::rl::BestCheckpointRule rule;
  auto round = [](int iteration, double score) {
    rcbc::rl::EvaluationRound r;
    r.iteration = iteration;
    r.score = score;
    return r;
  };
  EXPECT_FALSE(rule.any());
  EXPECT_TRUE(rule.offer(round(10, -5.0)));  // the first is the best so far, even a negative one
  EXPECT_TRUE(rule.offer(round(20, 3.0)));
  EXPECT_FALSE(rule.offer(round(30, 2.5)));
  EXPECT_TRUE(rule.offer(round(40, 3.0)));  // a tie: the later round, more training
  EXPECT_EQ(rule.bestIteration(), 40);
  EXPECT_DOUBLE_EQ(rule.bestScore(), 3.0);
}

TEST(CheckpointSelection, AmongEqualScoresARoundWhoseSteeringKeepsTheOrderAcrossAlphaGoesFirst) {
  using rcbc::rl::smoothnessKeepsOrder;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(smoothnessKeepsOrder({0.0, 0.5, 1.0}, {0.020, 0.019, 0.030}, 0.1));   // -5 %
  EXPECT_FALSE(smoothnessKeepsOrder({0.0, 0.5, 1.0}, {0.020, 0.017, 0.030}, 0.1));  // -15 %
  EXPECT_TRUE(smoothnessKeepsOrder({1.0, 0.0, 0.5}, {0.030, 0.020, 0.019}, 0.1));   // taken by alpha
  EXPECT_FALSE(smoothnessKeepsOrder({0.0, 0.5, 1.0}, {0.020, kNaN, 0.017}, 0.1));   // NaN left out
  EXPECT_TRUE(smoothnessKeepsOrder({0.3}, {0.05}, 0.1));
  EXPECT_THROW(smoothnessKeepsOrder({0.0, 1.0}, {0.02}, 0.1), std::invalid_argument);

  rcbc::rl::BestCheckpointRule rule(0.1);
  auto round = [](int iteration, double score, double sm_at_1) {
    rcbc::rl::EvaluationRound r;
    r.iteration = iteration;
    r.score = score;
    r.alphas = {0.0, 1.0};
    r.smoothness = {0.02, sm_at_1};
    return r;
  };
  EXPECT_TRUE(rule.offer(round(10, 3.0, 0.03)));
  EXPECT_FALSE(rule.offer(round(20, 3.0, 0.01)));  // the same score, Sm falls by half
  EXPECT_FALSE(rule.offer(round(30, 2.0, 0.03)));  // a lower score, whatever its Sm
  EXPECT_TRUE(rule.offer(round(40, 4.0, 0.01)));   // the threshold first: a higher score wins
  EXPECT_TRUE(rule.offer(round(50, 4.0, 0.03)));
  EXPECT_FALSE(rule.offer(round(60, 4.0, 0.01)));
  EXPECT_TRUE(rule.offer(round(70, 4.0, 0.025)));  // a tie that keeps the order: the later round
  EXPECT_EQ(rule.bestIteration(), 70);
}

TEST(CheckpointSelection, LapSteeringSmoothnessIsTheFirstLapsAsTheDrivingReportMeasuresIt) {
  rcbc::rl::EvaluationResult r;
  r.metric_names = {"speed", "steering", "laps_completed"};
  std::vector<double> speed(200, 30.0), steering(200), laps(200, 0.0);
  for (int t = 0; t < 200; ++t) steering[t] = 0.1 * std::sin(0.2 * t) + (t >= 120 ? 0.3 * (t % 2) : 0.0);
  r.metric_traces = {{speed, steering, laps}};
  // No lap: the whole episode.
  EXPECT_DOUBLE_EQ(rcbc::rl::lapSteeringSmoothness(r), rcbc::metrics::windowedCapsSmoothness(steering, 50.0));
  // The lap completes at step 100 (index 99): that step is the lap's last, the jitter after it is not.
  for (int t = 99; t < 200; ++t) r.metric_traces[0][2][t] = 1.0;
  const std::vector<double> lap(steering.begin(), steering.begin() + 100);
  EXPECT_DOUBLE_EQ(rcbc::rl::lapSteeringSmoothness(r), rcbc::metrics::windowedCapsSmoothness(lap, 50.0));
  EXPECT_LT(rcbc::rl::lapSteeringSmoothness(r), rcbc::metrics::windowedCapsSmoothness(steering, 50.0));
  // An env without steering (Grid-World, MuJoCo): not measured.
  r.metric_names = {"speed", "angle", "laps_completed"};
  EXPECT_TRUE(std::isnan(rcbc::rl::lapSteeringSmoothness(r)));
}

TEST(CheckpointSelection, OnlyAMethodWithARewardThresholdCapsItsReturn) {
  const auto demos = rcbc::test::targetReachDemonstrations();
  TargetReachEnv env;
  TrainerConfig cfg = reachConfig("ppo");
  cfg.rcbc.r_base = -100.0;
  cfg.rcbc.r_max = -10.0;
  Trainer ppo(env, cfg, &demos);
  EXPECT_EQ(ppo.evaluationThreshold(0.5), kInf);
  cfg.algorithm = "rcbc";
  Trainer rcbc(env, cfg, &demos);
  EXPECT_DOUBLE_EQ(rcbc.evaluationThreshold(0.5), -55.0);
  const rcbc::rl::EvaluationRound r = rcbc::rl::evaluateTrainer(rcbc, {0.0, 1.0}, 2, 11, 0);
  ASSERT_EQ(r.returns.size(), 2u);
  EXPECT_DOUBLE_EQ(r.thresholds[0], -100.0);
  EXPECT_DOUBLE_EQ(r.thresholds[1], -10.0);
  EXPECT_DOUBLE_EQ(r.score, (std::min(r.returns[0], -100.0) + std::min(r.returns[1], -10.0)) / 2.0);
  EXPECT_DOUBLE_EQ(rcbc.policy().alpha(), rcbc.alpha());  // restored after the round
}

TEST(StartCheckpoint, AConditionedRunStartsFromAFixedPolicyAndActsAsItAtEveryAlpha) {
  const auto demos = rcbc::test::targetReachDemonstrations();
  TargetReachEnv env;
  Trainer source(env, reachConfig("ppo"), &demos);
  source.iterate();
  const std::string path = tempPath("start_source.ckpt");
  source.save(path);

  TrainerConfig cfg = reachConfig("rcbc");
  cfg.start_checkpoint = path;
  cfg.policy.alpha_conditioned = true;
  cfg.rcbc.alpha_samples = {0.0, 0.5, 1.0};
  Trainer started(env, cfg, &demos);
  ASSERT_EQ(started.policy().inputSize(), source.policy().inputSize() + 1);
  Policy copy = started.policy();
  for (double x : {-1.5, 0.0, 0.7}) {
    const Eigen::VectorXd obs = Eigen::VectorXd::Constant(1, x);
    const Eigen::VectorXd expected = source.policy().actDeterministic(obs);
    for (double a : {0.0, 0.5, 1.0}) {
      copy.setAlpha(a);
      EXPECT_NEAR(copy.actDeterministic(obs)[0], expected[0], 1e-6) << "x " << x << " alpha " << a;
    }
  }
  // Without start_checkpoint the same configuration starts from its own random network.
  cfg.start_checkpoint.clear();
  Trainer fresh(env, cfg, &demos);
  EXPECT_GT((fresh.policy().parameters() - started.policy().parameters()).norm(), 1e-3);
  std::remove(path.c_str());
}

TEST(StartCheckpoint, ANetworkOfAnotherShapeIsRefusedNamingWhatDiffers) {
  const auto demos = rcbc::test::targetReachDemonstrations();
  TargetReachEnv env;
  TrainerConfig small = reachConfig("ppo");
  small.policy.hidden_sizes = {8};
  Trainer source(env, small, &demos);
  const std::string path = tempPath("start_small.ckpt");
  source.save(path);
  TrainerConfig cfg = reachConfig("rcbc");
  cfg.start_checkpoint = path;
  try {
    Trainer t(env, cfg, &demos);
    ADD_FAILURE() << "a 8-unit network started a 64-64 one";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hidden_sizes"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  cfg.start_checkpoint = "/nonexistent/start.ckpt";
  EXPECT_ANY_THROW(Trainer(env, cfg, &demos));
  std::remove(path.c_str());
}

TEST(DeterministicAlphaEstimate, EachAlphaGetsItsOwnDeterministicReturnAndLambda) {
  const auto demos = rcbc::test::targetReachDemonstrations();
  TargetReachEnv env;
  TrainerConfig cfg = reachConfig("rcbc");
  cfg.policy.alpha_conditioned = true;
  cfg.rcbc.alpha_samples = {0.0, 1.0};
  cfg.rcbc.estimate = rcbc::rl::ConstraintEstimate::DeterministicReturn;
  cfg.rcbc.estimate_every = 2;
  cfg.rcbc.r_base = -1000.0;  // met by any policy: lambda falls
  cfg.rcbc.r_max = 0.0;       // the best return possible is below 0: lambda rises
  cfg.rcbc.lagrange.initial = 1.0;
  cfg.rcbc.lagrange.learning_rate = 0.5;
  Trainer t(env, cfg, &demos);
  const auto first = t.iterate();  // iteration 1: no estimate
  EXPECT_EQ(first.estimate_steps, 0);
  EXPECT_EQ(t.lambdaPerAlpha(), (std::vector<double>{1.0, 1.0}));
  const auto second = t.iterate();
  EXPECT_EQ(second.estimate_steps, 2 * 40);  // one 40-step deterministic episode per alpha
  const std::vector<double> lambda = t.lambdaPerAlpha();
  EXPECT_LT(lambda[0], 1.0);
  EXPECT_GT(lambda[1], 1.0);
}
