// Resuming is exact: N + M iterations in one go equal N iterations, save, load into a fresh
// trainer, M iterations (parameters, multipliers and every learning statistic), for every
// algorithm and multiplier kind. The envs here have fixed-length episodes that end at the
// iteration boundaries, so no episode is in progress when the checkpoint is taken.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <sstream>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/trainer.h"
#include "rl_test_envs.h"

using rcbc::rl::MultiplierKind;
using rcbc::rl::Trainer;
using rcbc::rl::TrainerConfig;

namespace {

constexpr int kBefore = 3, kAfter = 3;

// Every learning statistic of an iteration (not the wall-clock ones), to 17 digits.
std::string row(const rcbc::rl::IterationStats& s) {
  std::ostringstream out;
  out.precision(17);
  out << s.iteration << ' ' << s.env_steps << ' ' << s.estimate_steps << ' ' << s.estimate_return << ' '
      << s.episodes << ' ' << s.mean_episode_return << ' ' << s.mean_episode_length << ' ' << s.divergences
      << ' ' << s.alpha << ' ' << s.threshold << ' ' << s.lambda << ' ' << s.mu << ' ' << s.constraint << ' '
      << s.bc_loss << ' ' << s.bc_trimmed << ' ' << s.policy_loss << ' ' << s.value_loss << ' ' << s.entropy
      << ' ' << s.approx_kl << ' ' << s.clip_fraction << ' ' << s.discriminator_loss;
  for (double m : s.metric_means) out << ' ' << m;
  return out.str();
}

struct Case {
  std::string name;
  bool discrete;  // LineWalk (tabular-capable) instead of TargetReach
  std::function<void(TrainerConfig&)> configure;
  int envs = 1;
};

TrainerConfig baseConfig(bool discrete) {
  TrainerConfig cfg;
  cfg.seed = 11;
  cfg.ppo.steps_per_iteration = discrete ? 40 : 80;  // 4 LineWalk / 2 TargetReach episodes
  cfg.ppo.minibatch_size = 20;
  cfg.ppo.epochs = 2;
  cfg.rcbc.r_max = discrete ? 8.0 : -3.0;
  cfg.rcbc.alpha = discrete ? 0.5 : 2.0;  // TargetReach returns are negative: R_hat = -6
  cfg.rcbc.lagrange.learning_rate = 0.3;
  cfg.rcbc.bc_minibatch_size = 16;
  cfg.constrain2.bc_minibatch_size = 16;
  cfg.gail.minibatch_size = 20;
  cfg.gail.epochs = 2;
  return cfg;
}

// Runs `iterations` iterations of a fresh trainer (loading `from` first if given) on fresh envs.
struct TrainingRun {
  std::vector<std::string> rows;
  Eigen::VectorXf parameters;
  std::vector<double> multiplier;
  std::vector<double> lambda_per_alpha;
  double lambda_at_start = 0.0;
};

TrainingRun train(const Case& c, int iterations, const std::string& from, const std::string& save_to) {
  const auto corridor_demos = rcbc::test::corridorLeftDemonstrations();
  const auto reach_demos = rcbc::test::targetReachDemonstrations();
  std::vector<std::unique_ptr<rcbc::envs::Env>> envs;
  std::vector<rcbc::envs::Env*> pointers;
  for (int i = 0; i < c.envs; ++i) {
    if (c.discrete) {
      envs.push_back(std::make_unique<rcbc::test::LineWalkEnv>());
    } else {
      envs.push_back(std::make_unique<rcbc::test::TargetReachEnv>());
    }
    pointers.push_back(envs.back().get());
  }
  TrainerConfig cfg = baseConfig(c.discrete);
  c.configure(cfg);
  Trainer trainer(pointers, cfg, c.discrete ? &corridor_demos : &reach_demos);
  if (!from.empty()) trainer.load(from);
  TrainingRun run;
  for (int i = 0; i < iterations; ++i) run.rows.push_back(row(trainer.iterate()));
  if (!save_to.empty()) trainer.save(save_to);
  run.parameters = trainer.policy().parameters();
  run.multiplier = trainer.multiplier().values();
  run.lambda_per_alpha = trainer.lambdaPerAlpha();
  const Eigen::VectorXd start =
      c.discrete ? rcbc::test::CorridorEnv::oneHot(2) : Eigen::VectorXd::Constant(1, 0.0);
  run.lambda_at_start = trainer.lambdaAt(start, c.discrete ? 2 : -1);
  return run;
}

std::vector<Case> cases() {
  auto alg = [](const std::string& a) { return [a](TrainerConfig& c) { c.algorithm = a; }; };
  auto rcbc = [](std::function<void(TrainerConfig&)> more) {
    return [more](TrainerConfig& c) {
      c.algorithm = "rcbc";
      more(c);
    };
  };
  auto conditioned = [](TrainerConfig& c) {
    c.policy.alpha_conditioned = true;
    c.rcbc.alpha_samples = {0.3, 0.6, 0.9};
  };
  return {
      {"ppo", false, alg("ppo")},
      {"ppo_rs", false,
       [](TrainerConfig& c) {
         c.algorithm = "ppo_rs";
         c.reward_shaping = [](const rcbc::envs::Step& s) { return -0.1 * s.metrics.at(0); };
       }},
      {"ppo_gail", false, alg("ppo_gail")},
      {"ppo_gail_discrete", true, alg("ppo_gail")},
      {"constrain2", false, alg("constrain2")},
      {"rcbc_global", false, rcbc([](TrainerConfig&) {})},
      {"rcbc_global_pid", false, rcbc([](TrainerConfig& c) {
         c.rcbc.lagrange.update = rcbc::rl::MultiplierUpdate::Pid;
         c.rcbc.lagrange.kp = 0.2;
         c.rcbc.lagrange.kd = 0.1;
       })},
      {"rcbc_network", false, rcbc([](TrainerConfig& c) { c.rcbc.multiplier = MultiplierKind::Network; })},
      {"rcbc_tabular", true, rcbc([](TrainerConfig& c) {
         c.rcbc.multiplier = MultiplierKind::Tabular;
         c.rcbc.bc_label_smoothing = 0.1;
       })},
      {"rcbc_normalize_rewards", false, rcbc([](TrainerConfig& c) { c.ppo.normalize_rewards = true; })},
      {"rcbc_critic_q", false,
       rcbc([](TrainerConfig& c) { c.rcbc.estimate = rcbc::rl::ConstraintEstimate::CriticQ; })},
      {"rcbc_deterministic_return", false,
       rcbc([](TrainerConfig& c) { c.rcbc.estimate = rcbc::rl::ConstraintEstimate::DeterministicReturn; })},
      {"rcbc_bc_trim_min_std", false, rcbc([](TrainerConfig& c) {
         c.rcbc.bc_trim = 2.0;
         c.rcbc.bc_min_std = 0.2;
       })},
      {"rcbc_alpha_conditioned", false, rcbc(conditioned)},
      {"rcbc_alpha_uniform", false, rcbc([conditioned](TrainerConfig& c) {
         conditioned(c);
         c.rcbc.alpha_uniform = true;
       })},
      {"rcbc_alpha_conditioned_tabular", true, rcbc([conditioned](TrainerConfig& c) {
         conditioned(c);
         c.rcbc.multiplier = MultiplierKind::Tabular;
       })},
      {"rcbc_two_envs", false, rcbc([](TrainerConfig&) {}), 2},
      {"ppo_normalize_rewards_two_envs", false,
       [](TrainerConfig& c) {
         c.algorithm = "ppo";
         c.ppo.normalize_rewards = true;
       },
       2},
  };
}

void expectSameRuns(const Case& c, const TrainingRun& whole, const TrainingRun& resumed) {
  ASSERT_EQ(whole.rows.size(), static_cast<std::size_t>(kBefore + kAfter)) << c.name;
  ASSERT_EQ(resumed.rows.size(), static_cast<std::size_t>(kAfter)) << c.name;
  for (int i = 0; i < kAfter; ++i)
    EXPECT_EQ(resumed.rows[i], whole.rows[kBefore + i]) << c.name << " iteration " << kBefore + i + 1;
  ASSERT_EQ(resumed.parameters.size(), whole.parameters.size());
  EXPECT_EQ(std::memcmp(resumed.parameters.data(), whole.parameters.data(),
                        whole.parameters.size() * sizeof(float)),
            0)
      << c.name;
  EXPECT_EQ(resumed.multiplier, whole.multiplier) << c.name;
  EXPECT_EQ(resumed.lambda_per_alpha, whole.lambda_per_alpha) << c.name;
  EXPECT_EQ(resumed.lambda_at_start, whole.lambda_at_start) << c.name;
}

}  // namespace

TEST(Resume, EveryAlgorithmAndMultiplierResumesExactly) {
  for (const Case& c : cases()) {
    const std::string path = ::testing::TempDir() + "rcbc_resume_" + c.name + ".ckpt";
    const TrainingRun whole = train(c, kBefore + kAfter, "", "");
    train(c, kBefore, "", path);
    const TrainingRun resumed = train(c, kAfter, path, "");
    expectSameRuns(c, whole, resumed);
    std::remove(path.c_str());
  }
}

TEST(Resume, ModelCorrectionResumesExactly) {
  // The correction checkpoint: a short PPO run on LineWalk; both forms of Eq. 7.
  const std::string old_path = ::testing::TempDir() + "rcbc_resume_old.ckpt";
  train({"old", true, [](TrainerConfig& c) { c.algorithm = "ppo"; }}, 2, "", old_path);
  for (const auto estimate :
       {rcbc::rl::ConstraintEstimate::EpisodeReturn, rcbc::rl::ConstraintEstimate::DiscountedEpisodeReturn}) {
    const Case c{"correction_" + rcbc::rl::toString(estimate), true, [&](TrainerConfig& cfg) {
                   cfg.algorithm = "rcbc";
                   cfg.rcbc.correction_checkpoint = old_path;
                   cfg.rcbc.estimate = estimate;
                 }};
    const std::string path = ::testing::TempDir() + "rcbc_resume_" + c.name + ".ckpt";
    const TrainingRun whole = train(c, kBefore + kAfter, "", "");
    train(c, kBefore, "", path);
    expectSameRuns(c, whole, train(c, kAfter, path, ""));
    std::remove(path.c_str());
  }
  std::remove(old_path.c_str());
}

TEST(Resume, WithoutTheSavedStreamsTheRunDiffers) {
  // The check above can fail: a checkpoint stripped of the random streams and Adam state (what
  // save() wrote before it saved them) resumes into another run.
  const Case c{"rcbc_global", false, [](TrainerConfig& cfg) { cfg.algorithm = "rcbc"; }};
  const std::string path = ::testing::TempDir() + "rcbc_resume_stripped.ckpt";
  const TrainingRun whole = train(c, kBefore + kAfter, "", "");
  train(c, kBefore, "", path);
  rcbc::nn::Checkpoint full = rcbc::nn::Checkpoint::load(path);
  rcbc::nn::Checkpoint stripped;
  for (const auto& [key, value] : full.metadata()) {
    if (key.find("rng") == std::string::npos) stripped.setMeta(key, value);
  }
  for (const auto& [name, tensor] : full.tensors()) {
    stripped.addTensor(name, tensor.matrix());
  }
  stripped.save(path);
  const TrainingRun resumed = train(c, kAfter, path, "");
  EXPECT_NE(resumed.rows, std::vector<std::string>(whole.rows.begin() + kBefore, whole.rows.end()));
  std::remove(path.c_str());
}
