// Trainer collection: parallel collection from several envs (one thread each) and the
// deterministic-rollout constraint estimate (rcbc.estimate deterministic_return).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "rcbc/envs/env_factory.h"
#include "rcbc/rl/trainer.h"
#include "rcbc/rl/trainer_options.h"
#include "rl_test_envs.h"
#include "seed_offset.h"

using rcbc::rl::Trainer;
using rcbc::rl::TrainerConfig;
using rcbc::test::TargetReachEnv;

namespace {

// TargetReach that counts its steps and resets; throws from step() once `fail_at` steps are done.
class CountingReachEnv : public TargetReachEnv {
 public:
  explicit CountingReachEnv(long long fail_at = -1) : fail_at_(fail_at) {}
  void reset(rcbc::Rng& rng, rcbc::envs::Step& step) override {
    ++resets;
    TargetReachEnv::reset(rng, step);
  }
  void step(const Eigen::VectorXd& action, rcbc::envs::Step& step) override {
    if (steps == fail_at_) throw std::runtime_error("CountingReachEnv: simulator lost");
    ++steps;
    TargetReachEnv::step(action, step);
  }
  long long steps = 0;
  long long resets = 0;

 private:
  long long fail_at_;
};

// RCBC with reward and observation normalisation: every per-env state the collectors keep.
TrainerConfig rcbcConfig(std::uint64_t seed, int steps) {
  TrainerConfig cfg;
  cfg.algorithm = "rcbc";
  cfg.seed = seed;
  cfg.ppo.steps_per_iteration = steps;
  cfg.ppo.minibatch_size = 32;
  cfg.ppo.epochs = 2;
  cfg.ppo.normalize_rewards = true;
  cfg.rcbc.r_max = 0.0;  // best return of TargetReach
  cfg.rcbc.alpha = 1.0;
  cfg.rcbc.normalization = rcbc::rl::ConstraintNormalization::None;
  cfg.rcbc.lagrange.learning_rate = 0.1;
  return cfg;
}

bool sameBits(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

}  // namespace

TEST(ParallelCollection, TwoEnvsSplitEachIterationsStepsAndReproduce) {
  const auto demos = rcbc::test::targetReachDemonstrations();
  struct Result {
    Eigen::VectorXf parameters;
    std::vector<double> lambda;
    long long steps0, steps1, env_steps;
    int episodes;
  };
  auto run = [&](std::uint64_t seed) {
    CountingReachEnv a, b;
    Trainer t({&a, &b}, rcbcConfig(seed, 101), &demos);
    EXPECT_EQ(t.numEnvs(), 2);
    Result r{};
    for (int i = 0; i < 3; ++i) {
      const auto s = t.iterate();
      EXPECT_EQ(s.env_steps, 101 * (i + 1));
      EXPECT_TRUE(std::isfinite(s.policy_loss) && std::isfinite(s.value_loss) && std::isfinite(s.bc_loss));
      if (s.episodes > 0) {
        EXPECT_TRUE(std::isfinite(s.mean_episode_return));
        EXPECT_DOUBLE_EQ(s.mean_episode_length, 40.0);
      }
      r.episodes += s.episodes;
    }
    r.parameters = t.policy().parameters();
    r.lambda = t.multiplier().values();
    r.steps0 = a.steps;
    r.steps1 = b.steps;
    r.env_steps = t.envSteps();
    return r;
  };
  const Result r1 = run(4), r2 = run(4);
  // 101 steps per iteration: env 0 collects 51, env 1 50; every step is counted once.
  EXPECT_EQ(r1.steps0, 3 * 51);
  EXPECT_EQ(r1.steps1, 3 * 50);
  EXPECT_EQ(r1.env_steps, 303);
  // Episodes of 40 steps finish on either env: floor(153 / 40) + floor(150 / 40).
  EXPECT_EQ(r1.episodes, 3 + 3);
  EXPECT_TRUE(sameBits(r1.parameters, r2.parameters)) << "two envs, same seed: not reproducible";
  EXPECT_EQ(r1.lambda, r2.lambda);

  // The second env's experience enters the update: one env with the same seed learns otherwise.
  CountingReachEnv single;
  Trainer one(single, rcbcConfig(4, 101), &demos);
  for (int i = 0; i < 3; ++i) one.iterate();
  EXPECT_FALSE(sameBits(one.policy().parameters(), r1.parameters));
}

TEST(ParallelCollection, OneEnvInAVectorIsTheSingleEnvTrainer) {
  const auto demos = rcbc::test::targetReachDemonstrations();
  CountingReachEnv a, b;
  Trainer by_ref(a, rcbcConfig(8, 100), &demos);
  Trainer by_vector(std::vector<rcbc::envs::Env*>{&b}, rcbcConfig(8, 100), &demos);
  for (int i = 0; i < 3; ++i) {
    const auto s = by_ref.iterate(), v = by_vector.iterate();
    EXPECT_EQ(std::memcmp(&s.lambda, &v.lambda, sizeof(double)), 0);
    EXPECT_EQ(s.episodes, v.episodes);
  }
  EXPECT_TRUE(sameBits(by_ref.policy().parameters(), by_vector.policy().parameters()));
}

TEST(ParallelCollection, PpoLearnsTargetReachingWithTwoEnvs) {
  // The single-env PPO learning test (rl_trainer_test) with the same budget split over two envs.
  // Calibrated over seeds 1-5: greedy return after 10 iterations of 1024 steps -1.11 .. -1.36
  // (one env: -0.77 .. -1.24); the initial policy scores about -20.
  TargetReachEnv a, b, eval_env;
  TrainerConfig cfg;
  cfg.seed = 3 + RCBC_SEED_OFFSET;
  cfg.ppo.steps_per_iteration = 1024;
  Trainer t({&a, &b}, cfg);
  const double before = t.evaluate(eval_env, 10, 99).meanReturn();
  for (int i = 0; i < 10; ++i) t.iterate();
  EXPECT_LT(before, -10.0);
  EXPECT_GT(t.evaluate(eval_env, 10, 99).meanReturn(), -3.0);
  EXPECT_EQ(t.envSteps(), 10240);
}

TEST(ParallelCollection, AnErrorInAnyEnvReachesTheCaller) {
  CountingReachEnv good, failing(30);
  TrainerConfig cfg;
  cfg.ppo.steps_per_iteration = 100;
  Trainer t({&good, &failing}, cfg);
  EXPECT_THROW(
      {
        try {
          t.iterate();
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("simulator lost"), std::string::npos) << e.what();
          throw;
        }
      },
      std::runtime_error);
}

TEST(ParallelCollection, RejectsUnusableEnvSets) {
  TargetReachEnv a, b;
  rcbc::test::CorridorEnv corridor;
  TrainerConfig cfg;
  EXPECT_THROW(Trainer(std::vector<rcbc::envs::Env*>{}, cfg), std::invalid_argument);
  EXPECT_THROW(Trainer({&a, &a}, cfg), std::invalid_argument);
  EXPECT_THROW(Trainer({&a, &corridor}, cfg), std::invalid_argument);
  EXPECT_THROW(Trainer({&a, nullptr}, cfg), std::invalid_argument);
  cfg.ppo.steps_per_iteration = 1;
  EXPECT_THROW(Trainer({&a, &b}, cfg), std::invalid_argument);
}

TEST(DeterministicEstimate, RunsCountedMeanActionEpisodesAndSetsTheConstraint) {
  const auto demos = rcbc::test::targetReachDemonstrations();
  CountingReachEnv env;
  TrainerConfig cfg = rcbcConfig(2, 256);
  rcbc::rl::setTrainerOption(cfg, "rcbc.estimate", "deterministic_return");
  rcbc::rl::setTrainerOption(cfg, "rcbc.estimate_episodes", "2");
  rcbc::rl::setTrainerOption(cfg, "rcbc.estimate_every", "2");
  Trainer t(env, cfg, &demos);
  const double lambda0 = t.multiplier().value();

  const auto s1 = t.iterate();  // no estimate on odd iterations: lambda unchanged
  EXPECT_EQ(s1.estimate_steps, 0);
  EXPECT_TRUE(std::isnan(s1.estimate_return));
  EXPECT_TRUE(std::isnan(s1.constraint));
  EXPECT_EQ(s1.lambda, lambda0);
  EXPECT_EQ(env.steps, 256);

  const auto s2 = t.iterate();
  EXPECT_EQ(s2.estimate_steps, 2 * 40);  // two whole 40-step episodes with the mean action
  EXPECT_EQ(s2.env_steps, 2 * 256 + 80);
  EXPECT_EQ(env.steps, s2.env_steps);  // every env step is counted
  EXPECT_TRUE(std::isfinite(s2.estimate_return));
  EXPECT_LE(s2.estimate_return, 0.0);
  EXPECT_DOUBLE_EQ(s2.constraint, s2.estimate_return - s2.threshold);
  // The constraint (return >= 0 for every episode) is violated: lambda rises by lr * |C|.
  EXPECT_NEAR(s2.lambda, lambda0 - 0.1 * s2.constraint, 1e-5);  // stats.lambda is a float mean

  const auto s3 = t.iterate();
  EXPECT_EQ(s3.estimate_steps, 0);
  const auto s4 = t.iterate();
  EXPECT_EQ(s4.estimate_steps, 80);
  EXPECT_EQ(t.envSteps(), 4 * 256 + 160);
}

TEST(DeterministicEstimate, BaselinesAndStateMultipliersKeepTheirOwnEstimate) {
  const auto demos = rcbc::test::targetReachDemonstrations();
  CountingReachEnv env;
  TrainerConfig cfg = rcbcConfig(2, 256);
  cfg.rcbc.estimate = rcbc::rl::ConstraintEstimate::DeterministicReturn;
  cfg.algorithm = "ppo";  // the reported constraint comes from the training episodes
  Trainer ppo(env, cfg);
  const auto s = ppo.iterate();
  EXPECT_EQ(s.estimate_steps, 0);
  EXPECT_EQ(s.env_steps, 256);
  EXPECT_DOUBLE_EQ(s.constraint, s.mean_episode_return - s.threshold);

  cfg.algorithm = "rcbc";
  cfg.rcbc.multiplier = rcbc::rl::MultiplierKind::Network;
  EXPECT_THROW(Trainer(env, cfg, &demos), std::invalid_argument);
  cfg.rcbc.multiplier = rcbc::rl::MultiplierKind::Global;
  cfg.rcbc.estimate_episodes = 0;
  EXPECT_THROW(Trainer(env, cfg, &demos), std::invalid_argument);
  EXPECT_THROW(rcbc::rl::setTrainerOption(cfg, "rcbc.estimate_every", "0"), std::invalid_argument);
}
