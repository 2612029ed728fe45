// Trainer: reproducibility, a PPO learning test, PPO+RS / PPO+GAIL / Constrain2 behaviour,
// checkpoints and evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "rcbc/rl/trainer.h"
#include "rl_test_envs.h"
#include "seed_offset.h"

using rcbc::rl::Trainer;
using rcbc::rl::TrainerConfig;
using rcbc::test::CorridorEnv;
using rcbc::test::TargetReachEnv;

namespace {

TrainerConfig corridorConfig(const std::string& algorithm, std::uint64_t seed) {
  TrainerConfig cfg;
  cfg.algorithm = algorithm;
  cfg.seed = seed + RCBC_SEED_OFFSET;
  cfg.ppo.steps_per_iteration = 256;
  cfg.ppo.epochs = 4;
  cfg.rcbc.r_max = 1.0;
  cfg.rcbc.lagrange.learning_rate = 0.5;
  return cfg;
}

std::vector<int> greedyPath(Trainer& t, rcbc::envs::Env& env) { return t.evaluate(env, 1, 7).paths.at(0); }

}  // namespace

TEST(TrainerTest, SameSeedGivesBitIdenticalRuns) {
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  const auto reach = rcbc::test::targetReachDemonstrations();
  struct Case {
    std::string algorithm;
    rcbc::rl::MultiplierKind kind;
    bool corridor;
  };
  for (const Case& c : {Case{"ppo", rcbc::rl::MultiplierKind::Global, false},
                        Case{"ppo_gail", rcbc::rl::MultiplierKind::Global, false},
                        Case{"rcbc", rcbc::rl::MultiplierKind::Tabular, true},
                        Case{"rcbc", rcbc::rl::MultiplierKind::Network, false},
                        Case{"constrain2", rcbc::rl::MultiplierKind::Global, true}}) {
    auto run = [&](std::uint64_t seed) {
      CorridorEnv corridor;
      TargetReachEnv target;
      rcbc::envs::Env& env = c.corridor ? static_cast<rcbc::envs::Env&>(corridor) : target;
      TrainerConfig cfg = corridorConfig(c.algorithm, seed);
      cfg.rcbc.multiplier = c.kind;
      cfg.ppo.max_episode_steps = 30;  // exercises trainer-side truncation on TargetReach
      Trainer t(env, cfg, c.corridor ? &demos : &reach);
      t.iterate();
      t.iterate();
      return std::make_pair(Eigen::VectorXf(t.policy().parameters()), t.multiplier().values());
    };
    const auto a = run(5), b = run(5), other = run(6);
    ASSERT_EQ(a.first.size(), b.first.size());
    EXPECT_EQ(std::memcmp(a.first.data(), b.first.data(), a.first.size() * sizeof(float)), 0) << c.algorithm;
    EXPECT_EQ(a.second, b.second);
    EXPECT_NE(a.first, other.first) << "the seed has no effect for " << c.algorithm;
  }
}

TEST(TrainerTest, PpoLearnsTargetReaching) {
  // Calibrated over seeds 1-5: greedy return after 10 iterations of 1024 steps was -0.77 .. -1.24;
  // the initial policy scores about -25, a random one about -30.
  TargetReachEnv env;
  TrainerConfig cfg;
  cfg.seed = 3 + RCBC_SEED_OFFSET;
  cfg.ppo.steps_per_iteration = 1024;
  Trainer t(env, cfg);
  const double before = t.evaluate(env, 10, 99).meanReturn();
  rcbc::rl::IterationStats s;
  for (int i = 0; i < 10; ++i) s = t.iterate();
  const auto eval = t.evaluate(env, 10, 99);
  EXPECT_LT(before, -10.0);
  EXPECT_GT(eval.meanReturn(), -3.0);
  EXPECT_GT(s.mean_episode_return, -10.0);
  EXPECT_EQ(s.iteration, 10);
  EXPECT_EQ(s.env_steps, 10240);
  EXPECT_EQ(s.episodes, 1024 / 40 + (s.iteration * 1024 % 40 < 1024 % 40 ? 1 : 0));
  ASSERT_EQ(s.metric_names.size(), 1u);
  EXPECT_LT(s.metric_means[0], 1.0);
  EXPECT_TRUE(std::isnan(s.bc_loss));  // no demonstrations
  EXPECT_GT(s.steps_per_second, 0.0);
  EXPECT_EQ(eval.lengths[0], 40);
}

TEST(TrainerTest, RewardNormalisationScalesTheCriticNotTheReportedReturn) {
  TargetReachEnv env_a, env_b;
  TrainerConfig cfg;
  cfg.ppo.steps_per_iteration = 512;
  Trainer plain(env_a, cfg);
  cfg.ppo.normalize_rewards = true;
  Trainer scaled(env_b, cfg);
  const auto a = plain.iterate();
  const auto b = scaled.iterate();
  // Same seed, same first rollout: identical reported returns; returns of about -20 per
  // episode become O(1) critic targets, so the value loss drops by orders of magnitude.
  EXPECT_DOUBLE_EQ(a.mean_episode_return, b.mean_episode_return);
  EXPECT_LT(b.value_loss, a.value_loss / 10.0);
  TrainerConfig bad = cfg;
  bad.algorithm = "rcbc";
  bad.rcbc.estimate = rcbc::rl::ConstraintEstimate::CriticQ;
  const auto demos = rcbc::test::targetReachDemonstrations();
  EXPECT_THROW(Trainer(env_a, bad, &demos), std::invalid_argument);
}

TEST(TrainerTest, RewardShapingChangesBehaviourNotReportedReturn) {
  CorridorEnv env;
  TrainerConfig plain = corridorConfig("ppo", 2);
  Trainer ppo(env, plain);
  for (int i = 0; i < 15; ++i) ppo.iterate();
  EXPECT_EQ(greedyPath(ppo, env).back(), 4);  // plain PPO takes the larger reward on the right

  TrainerConfig shaped = corridorConfig("ppo_rs", 2);
  shaped.reward_shaping = [](const rcbc::envs::Step& s) { return s.discrete_state == 0 ? 1.0 : 0.0; };
  CorridorEnv env2;
  Trainer rs(env2, shaped);
  rcbc::rl::IterationStats s;
  for (int i = 0; i < 15; ++i) s = rs.iterate();
  EXPECT_EQ(greedyPath(rs, env2).back(), 0);  // the bonus makes the left end better
  EXPECT_LE(s.mean_episode_return, 1.0);      // env reward only (shaped returns would reach 1.5)
  EXPECT_GT(s.mean_episode_return, 0.3);
  TrainerConfig missing = corridorConfig("ppo_rs", 2);
  EXPECT_THROW(Trainer(env2, missing), std::invalid_argument);
}

TEST(TrainerTest, GailDiscriminatorSeparatesPolicyFromDemonstrations) {
  // Calibrated over seeds 1-4: discriminator loss 1.09-1.30 after 1 iteration, 0.47-0.53 after 6;
  // greedy return after 10 iterations -0.89 .. -1.16.
  TargetReachEnv env;
  const auto demos = rcbc::test::targetReachDemonstrations();
  TrainerConfig cfg;
  cfg.algorithm = "ppo_gail";
  cfg.seed = 2 + RCBC_SEED_OFFSET;
  cfg.ppo.steps_per_iteration = 1024;
  Trainer t(env, cfg, &demos);
  const rcbc::rl::IterationStats first = t.iterate();
  rcbc::rl::IterationStats s;
  for (int i = 0; i < 5; ++i) s = t.iterate();
  EXPECT_LT(first.discriminator_loss, 2 * std::log(2.0) + 0.1);  // starts near chance level
  EXPECT_LT(s.discriminator_loss, 0.8);
  for (int i = 0; i < 4; ++i) s = t.iterate();
  EXPECT_GT(t.evaluate(env, 10, 99).meanReturn(), -3.0);
  EXPECT_TRUE(std::isfinite(s.bc_loss));  // NLL of the demonstrations is reported
  EXPECT_THROW(Trainer(env, cfg, nullptr), std::invalid_argument);
}

TEST(TrainerTest, Constrain2MultiplierRisesAndPolicyClones) {
  CorridorEnv env;
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  TrainerConfig cfg = corridorConfig("constrain2", 3);
  cfg.constrain2.multiplier.initial = 0.5;
  cfg.constrain2.multiplier.learning_rate = 1.0;
  Trainer t(env, cfg, &demos);
  rcbc::rl::IterationStats first = t.iterate(), s;
  for (int i = 0; i < 15; ++i) s = t.iterate();
  EXPECT_GT(t.multiplier().value(), 0.5);  // NLL > 1e-10 throughout: mu keeps rising
  EXPECT_LT(s.bc_loss, first.bc_loss);
  EXPECT_EQ(greedyPath(t, env).back(), 0);
}

TEST(TrainerTest, CheckpointRestoresLearnerState) {
  CorridorEnv env;
  const auto demos = rcbc::test::corridorLeftDemonstrations();
  TrainerConfig cfg = corridorConfig("rcbc", 8);
  cfg.rcbc.multiplier = rcbc::rl::MultiplierKind::Tabular;
  Trainer a(env, cfg, &demos);
  a.iterate();
  a.iterate();
  a.setAlpha(0.3);
  const std::string path = ::testing::TempDir() + "rcbc_trainer.ckpt";
  a.save(path, {{"note", "test"}});
  const auto cp = rcbc::nn::Checkpoint::load(path);
  EXPECT_EQ(cp.meta("algorithm"), "rcbc");
  EXPECT_EQ(cp.meta("env"), "corridor");
  EXPECT_EQ(cp.meta("note"), "test");
  EXPECT_DOUBLE_EQ(cp.metaDouble("alpha"), 0.3);

  CorridorEnv env2;
  cfg.seed = 99;
  Trainer b(env2, cfg, &demos);
  b.load(path);
  EXPECT_EQ(b.policy().parameters(), a.policy().parameters());
  EXPECT_EQ(b.multiplier().values(), a.multiplier().values());
  EXPECT_EQ(b.policy().normalizer().mean(), a.policy().normalizer().mean());
  EXPECT_DOUBLE_EQ(b.alpha(), 0.3);
  EXPECT_EQ(b.iteration(), 2);
  EXPECT_EQ(b.envSteps(), 512);

  TargetReachEnv other;
  TrainerConfig ocfg;
  Trainer c(other, ocfg);
  EXPECT_THROW(c.load(path), std::runtime_error);
  std::remove(path.c_str());
  EXPECT_THROW(a.setAlpha(-1.0), std::invalid_argument);
}

TEST(TrainerTest, EvaluationReportsPathsAndMetrics) {
  CorridorEnv env;
  TrainerConfig cfg = corridorConfig("ppo", 1);
  Trainer t(env, cfg);
  const auto r = t.evaluate(env, 2, 3, 5, true);
  ASSERT_EQ(r.paths.size(), 2u);
  EXPECT_EQ(r.paths[0].front(), 2);  // the reset state comes first
  EXPECT_EQ(static_cast<int>(r.paths[0].size()), r.lengths[0] + 1);
  EXPECT_LE(r.lengths[0], 5);
  ASSERT_EQ(r.metric_names, std::vector<std::string>{"cell"});
  EXPECT_EQ(r.metric_means[0].size(), 1u);
  // Each step's metrics when asked for, whose mean is the episode's
  ASSERT_EQ(r.metric_traces.size(), 2u);
  ASSERT_EQ(r.metric_traces[0].size(), 1u);
  ASSERT_EQ(static_cast<int>(r.metric_traces[0][0].size()), r.lengths[0]);
  double sum = 0.0;
  for (double v : r.metric_traces[0][0]) sum += v;
  EXPECT_DOUBLE_EQ(sum / r.lengths[0], r.metric_means[0][0]);
  EXPECT_TRUE(t.evaluate(env, 1, 3, 5).metric_traces.empty());  // only when asked for
  // The in-progress training episode is abandoned; training continues normally.
  const auto s = t.iterate();
  EXPECT_EQ(s.env_steps, 256);
}

TEST(TrainerTest, SmoothnessWeightsOfTheWrongLengthAreAClearError) {
  TargetReachEnv env;  // one action dimension
  rcbc::rl::TrainerConfig cfg;
  cfg.algorithm = "ppo";
  cfg.ppo.action_smoothness = 1.0;
  cfg.ppo.smoothness_weights = {1.0, 0.0, 0.0};
  try {
    rcbc::rl::Trainer trainer(env, cfg);
    FAIL() << "three weights were accepted for one action output";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ppo.smoothness_weights has 3 entries"), std::string::npos)
        << e.what();
  }
  cfg.ppo.smoothness_weights = {1.0};
  EXPECT_NO_THROW({ rcbc::rl::Trainer accepted(env, cfg); });
}
