// Adding a method is one class and one registry line: plain behaviour cloning as an algorithm.
#include <gtest/gtest.h>

#include "rcbc/rl/algorithm.h"
#include "rcbc/rl/trainer.h"
#include "rcbc/rl/trainer_options.h"
#include "rl_test_envs.h"

namespace {

// Behaviour cloning: no surrogate term (weight 0 for every visited pair), the full BC NLL on a
// uniform minibatch of demonstrations each PPO minibatch. The critic still learns the env return.
class BehaviourCloning : public rcbc::rl::Algorithm {
 public:
  using Algorithm::Algorithm;
  void actorWeights(const int*, int count, Eigen::RowVectorXf& weights) const override {
    weights.setZero(count);
  }
  const rcbc::rl::BcBatch<float>* bcBatch(rcbc::Rng& rng) override {
    context_.demonstrations.sample(64, rng, batch_, [](int, int) { return 1.0f; });
    return &batch_;
  }

 private:
  rcbc::rl::BcBatch<float> batch_;
};

void registerBehaviourCloning() {
  static const bool once = [] {
    rcbc::rl::AlgorithmRegistry::instance().add({"bc", true, [](const rcbc::rl::AlgorithmContext& c) {
                                                   return std::make_unique<BehaviourCloning>(c);
                                                 }});
    return true;
  }();
  (void)once;
}

}  // namespace

TEST(AlgorithmRegistry, ANewMethodIsOneClassAndOneEntry) {
  registerBehaviourCloning();
  EXPECT_TRUE(rcbc::rl::needsDemonstrations("bc"));
  rcbc::rl::TrainerConfig cfg;
  rcbc::rl::setTrainerOption(cfg, "algorithm", "bc");  // the front ends accept it by name
  cfg.seed = 3;
  cfg.ppo.steps_per_iteration = 400;
  cfg.ppo.epochs = 4;
  cfg.ppo.learning_rate = 3e-3;
  rcbc::test::TargetReachEnv env, eval_env;
  EXPECT_THROW(rcbc::rl::Trainer(env, cfg), std::invalid_argument);  // it needs demonstrations
  const auto demos = rcbc::test::targetReachDemonstrations();
  rcbc::rl::Trainer trainer(env, cfg, &demos);
  const double before = trainer.evaluate(eval_env, 4, 9).meanReturn();
  rcbc::rl::IterationStats first = trainer.iterate(), last;
  for (int i = 0; i < 9; ++i) last = trainer.iterate();
  const double after = trainer.evaluate(eval_env, 4, 9).meanReturn();
  // Calibrated over seeds 1-5: BC NLL 0.92 -> -0.08 .. -0.20, greedy return -21.9 .. -21.7 ->
  // -0.78 .. -0.74 (the thresholds lie below the worst seed).
  EXPECT_LT(last.bc_loss, first.bc_loss - 0.7) << "BC NLL " << first.bc_loss << " -> " << last.bc_loss;
  EXPECT_GT(after, -2.0) << "greedy return " << before << " -> " << after;
  EXPECT_GT(after, before);
}

TEST(AlgorithmRegistry, UnknownAndDuplicateNamesAreRefused) {
  try {
    rcbc::rl::AlgorithmRegistry::instance().find("ppo2");
    FAIL() << "ppo2 was found";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "unknown algorithm 'ppo2' (choose ppo, ppo_rs, ppo_gail, rcbc, constrain2"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(rcbc::rl::AlgorithmRegistry::instance().add({"rcbc", false,
                                                            [](const rcbc::rl::AlgorithmContext& c) {
                                                              return std::make_unique<BehaviourCloning>(c);
                                                            }}),
               std::invalid_argument);
  EXPECT_FALSE(rcbc::rl::needsDemonstrations("ppo"));
  EXPECT_TRUE(rcbc::rl::needsDemonstrations("rcbc"));
}
