#include "rcbc/rl/trainer_options.h"

#include <gtest/gtest.h>

using rcbc::rl::setTrainerOption;
using rcbc::rl::TrainerConfig;

TEST(TrainerOptions, SetsNestedFieldsOfEveryKind) {
  TrainerConfig c;
  setTrainerOption(c, "algorithm", "rcbc");
  setTrainerOption(c, "ppo.learning_rate", "1e-3");
  setTrainerOption(c, "ppo.epochs", "4");
  setTrainerOption(c, "policy.hidden_sizes", "32,16");
  setTrainerOption(c, "policy.normalize_observations", "false");
  setTrainerOption(c, "rcbc.multiplier", "tabular");
  setTrainerOption(c, "rcbc.lagrange.update", "pid");
  setTrainerOption(c, "rcbc.lagrange.kp", "0.5");
  setTrainerOption(c, "constrain2.epsilon", "1e-10");
  setTrainerOption(c, "ppo.normalize_rewards", "true");
  setTrainerOption(c, "rcbc.alpha_samples", "0.2,0.6, 1.0");
  setTrainerOption(c, "rcbc.estimate", "discounted_episode_return");
  setTrainerOption(c, "rcbc.bc_label_smoothing", "0.05");
  setTrainerOption(c, "rcbc.bc_trim", "3");
  TrainerConfig d;
  setTrainerOption(d, "rcbc.estimate", "deterministic_return");
  setTrainerOption(d, "rcbc.estimate_episodes", "2");
  setTrainerOption(d, "rcbc.estimate_every", "4");
  EXPECT_EQ(d.rcbc.estimate, rcbc::rl::ConstraintEstimate::DeterministicReturn);
  EXPECT_EQ(d.rcbc.estimate_episodes, 2);
  EXPECT_EQ(d.rcbc.estimate_every, 4);
  EXPECT_EQ(c.algorithm, "rcbc");
  EXPECT_DOUBLE_EQ(c.ppo.learning_rate, 1e-3);
  EXPECT_EQ(c.ppo.epochs, 4);
  EXPECT_EQ(c.policy.hidden_sizes, (std::vector<int>{32, 16}));
  EXPECT_FALSE(c.policy.normalize_observations);
  EXPECT_EQ(c.rcbc.multiplier, rcbc::rl::MultiplierKind::Tabular);
  EXPECT_EQ(c.rcbc.lagrange.update, rcbc::rl::MultiplierUpdate::Pid);
  EXPECT_DOUBLE_EQ(c.rcbc.lagrange.kp, 0.5);
  EXPECT_DOUBLE_EQ(c.constrain2.epsilon, 1e-10);
  EXPECT_TRUE(c.ppo.normalize_rewards);
  EXPECT_EQ(c.rcbc.alpha_samples, (std::vector<double>{0.2, 0.6, 1.0}));
  EXPECT_EQ(c.rcbc.estimate, rcbc::rl::ConstraintEstimate::DiscountedEpisodeReturn);
  EXPECT_DOUBLE_EQ(c.rcbc.bc_label_smoothing, 0.05);
  EXPECT_DOUBLE_EQ(c.rcbc.bc_trim, 3.0);
}

TEST(TrainerOptions, RefusesMistakesNamingTheKeyAndChangesNothing) {
  TrainerConfig c;
  const double before = c.ppo.learning_rate;
  auto expectRefused = [&](const std::string& key, const std::string& value, const std::string& fragment) {
    try {
      setTrainerOption(c, key, value);
      ADD_FAILURE() << key << "=" << value << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expectRefused("ppo.learning_rat", "1", "unknown trainer option 'ppo.learning_rat'");
  expectRefused("ppo.learning_rate", "fast", "'ppo.learning_rate'");
  expectRefused("ppo.learning_rate", "-1", "outside");
  expectRefused("ppo.learning_rate", "nan", "finite");
  expectRefused("ppo.epochs", "2.5", "integer");
  expectRefused("rcbc.alpha", "1e400", "'rcbc.alpha'");
  expectRefused("algorithm", "sac", "'algorithm'");
  expectRefused("policy.hidden_sizes", "64,-1", "positive");
  expectRefused("rcbc.alpha_samples", "0.2,x", "not a number");
  expectRefused("rcbc.bc_label_smoothing", "1.5", "outside");
  expectRefused("rcbc.bc_trim", "-1", "outside");
  expectRefused("rcbc.estimate", "deterministic", "deterministic_return");
  expectRefused("rcbc.estimate_episodes", "0", "outside");
  EXPECT_DOUBLE_EQ(c.ppo.learning_rate, before);
  EXPECT_EQ(c.algorithm, "ppo");
}
