// rcbc.smoothness_scale_at_alpha_1 (and _geometric): RCBC weighs each smoothness run by the alpha of its
// input, the rollout's runs and the demonstration's alike.
#include <gtest/gtest.h>

#include <memory>
#include <set>

#include "rcbc/rl/algorithms.h"
#include "rcbc/rl/demonstration_inputs.h"
#include "rcbc/rl/trainer.h"
#include "rl_test_envs.h"

namespace {

rcbc::rl::TrainerConfig scaledConfig(double scale) {
  rcbc::rl::TrainerConfig cfg;
  cfg.algorithm = "rcbc";
  cfg.policy.alpha_conditioned = true;
  cfg.ppo.action_smoothness = 1.0;
  cfg.rcbc.demo_smoothness = 2.0;
  cfg.rcbc.alpha_samples = {0.2, 0.8};
  cfg.rcbc.smoothness_scale_at_alpha_1 = scale;
  return cfg;
}

rcbc::rl::EvaluationResult noEvaluation(int, std::uint64_t, int) { return {}; }

// RCBC on the target-reach task under `config`, with everything it refers to.
struct WeighingRcbc {
  explicit WeighingRcbc(const rcbc::rl::TrainerConfig& config)
      : cfg(config),
        rng(4),
        policy(env.observationSpace(), env.actionSpace(), cfg.policy, rng),
        inputs(&demos, env),
        context{cfg, policy, env, inputs, &rng, noEvaluation} {
    inputs.refresh(policy, 0.2);
    algorithm = std::make_unique<rcbc::rl::RcbcAlgorithm>(context);
  }

  // Three rollout runs of order 2 whose inputs have alpha 0, 0.5 and 1, weighed by RCBC.
  rcbc::rl::SmoothnessBatch<float> weighedRunsAtAlpha0HalfAnd1() {
    rcbc::rl::SmoothnessBatch<float> runs;
    runs.order = 2;
    for (auto& step : runs.steps) {
      step.setZero(policy.inputSize(), 3);
      step.row(policy.observationSize()) << 0.0f, 0.5f, 1.0f;
    }
    algorithm->weighSmoothnessRuns(runs);
    return runs;
  }

  rcbc::test::TargetReachEnv env;
  rcbc::data::DemonstrationDataset demos = rcbc::test::targetReachDemonstrations();
  rcbc::rl::TrainerConfig cfg;
  rcbc::Rng rng;
  rcbc::rl::Policy policy;
  rcbc::rl::DemonstrationInputs inputs;
  rcbc::rl::AlgorithmContext context;
  std::unique_ptr<rcbc::rl::RcbcAlgorithm> algorithm;
};

}  // namespace

TEST(RcbcSmoothnessTest, EachRunIsWeighedByItsAlpha) {
  for (double scale : {0.3, 1.0}) {
    WeighingRcbc fixture(scaledConfig(scale));
    const int alpha_row = fixture.policy.observationSize();

    // The rollout's runs: the weight follows the alpha row, 1 at alpha 0 to `scale` at alpha 1.
    const rcbc::rl::SmoothnessBatch<float> runs = fixture.weighedRunsAtAlpha0HalfAnd1();
    if (scale == 1.0) {
      EXPECT_EQ(runs.run_weights.size(), 0);
    } else {
      ASSERT_EQ(runs.run_weights.size(), 3);
      EXPECT_FLOAT_EQ(runs.run_weights[0], 1.0f);
      EXPECT_FLOAT_EQ(runs.run_weights[1], 0.65f);
      EXPECT_FLOAT_EQ(runs.run_weights[2], 0.3f);
    }

    // The demonstration's runs get a drawn alpha each, and that alpha's weight.
    const rcbc::rl::SmoothnessBatch<float>* demo = fixture.algorithm->smoothnessBatch(fixture.rng);
    ASSERT_NE(demo, nullptr);
    ASSERT_GT(demo->size(), 0);
    if (scale == 1.0) {
      EXPECT_EQ(demo->run_weights.size(), 0);
      continue;
    }
    ASSERT_EQ(demo->run_weights.size(), demo->size());
    std::set<float> seen;
    for (int k = 0; k < demo->size(); ++k) {
      const float alpha = demo->steps[0](alpha_row, k);
      seen.insert(alpha);
      EXPECT_FLOAT_EQ(demo->run_weights[k], 1.0f - 0.7f * alpha) << "run " << k;
    }
    EXPECT_EQ(seen.size(), 2u);  // both listed alphas were drawn
  }
}

TEST(RcbcSmoothnessTest, AGeometricScaleKeepsEachAlphaStepsRatio) {
  rcbc::rl::TrainerConfig cfg = scaledConfig(0.04);
  cfg.rcbc.smoothness_scale_geometric = true;
  WeighingRcbc fixture(cfg);
  const rcbc::rl::SmoothnessBatch<float> runs = fixture.weighedRunsAtAlpha0HalfAnd1();
  ASSERT_EQ(runs.run_weights.size(), 3);
  EXPECT_FLOAT_EQ(runs.run_weights[0], 1.0f);
  EXPECT_FLOAT_EQ(runs.run_weights[1], 0.2f);  // 0.04^0.5, where the linear weight is 0.52
  EXPECT_FLOAT_EQ(runs.run_weights[2], 0.04f);
}

TEST(RcbcSmoothnessTest, AScaleNeedsAlphaSamples) {
  rcbc::test::TargetReachEnv env;
  const auto demos = rcbc::test::targetReachDemonstrations();
  rcbc::rl::TrainerConfig cfg = scaledConfig(0.3);
  cfg.rcbc.alpha_samples.clear();
  try {
    rcbc::rl::Trainer trainer(env, cfg, &demos);
    FAIL() << "a smoothness scale without alpha_samples was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rcbc.smoothness_scale_at_alpha_1"), std::string::npos) << e.what();
  }
  cfg.rcbc.smoothness_scale_at_alpha_1 = 1.0;  // the default trains as before
  EXPECT_NO_THROW(rcbc::rl::Trainer(env, cfg, &demos));
}
