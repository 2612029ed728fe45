// MuJoCo failures provoked for real, through models MuJoCo 2.2 cannot integrate, and what the
// env and a training run do about them: the episode ends (Step::diverged), no NaN or infinity
// reaches the learner, the Trainer counts each one (IterationStats::divergences, the CSV's
// "divergences" column) and goes on. (The env's detection of one injected blow-up:
// mujoco_pendulum_test.)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "rcbc/envs/env_factory.h"
#include "rcbc/envs/mujoco_pendulum.h"
#include "rcbc/rl/trainer.h"

namespace fs = std::filesystem;
using rcbc::envs::Step;

namespace {

// A copy of a shipped model with one attribute changed, in the temp dir.
std::string modifiedModel(const std::string& file, const std::string& from, const std::string& to,
                          const std::string& out_name) {
  std::ifstream in(std::string(RCBC_SOURCE_DIR) + "/config/mujoco/" + file);
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = xml.find(from);
  if (at == std::string::npos) throw std::runtime_error(from + " not in " + file);
  xml.replace(at, from.size(), to);
  const fs::path path = fs::temp_directory_path() / (out_name + "_" + std::to_string(::getpid()) + ".xml");
  std::ofstream(path) << xml;
  return path.string();
}

// Joint damping 1e200: MuJoCo finds the first acceleration absurd (BADQACC), resets its data
// and integrates on from the reset state, and RK4's later stages overflow to inf and NaN
// within that same mj_step, which MuJoCo does not check again.
std::string overflowingDoublePendulum() {
  return modifiedModel("inverted_double_pendulum.xml", "<joint damping=\"0.05\"/>",
                       "<joint damping=\"1e200\"/>", "rcbc_overflowing_double_pendulum");
}

// The cart motor without its control limit and with gear 1e9: a sampled action of a few units
// gives a cart acceleration beyond MuJoCo's 1e10 limit (BADQACC), smaller ones keep the
// episode going, so a training run sees both.
std::string unlimitedMotorPendulum() {
  return modifiedModel("inverted_pendulum.xml", "gear=\"100\" ctrllimited=\"true\" ctrlrange=\"-3 3\"",
                       "gear=\"1e9\" ctrllimited=\"false\"", "rcbc_unlimited_motor_pendulum");
}

rcbc::rl::TrainerConfig smallPpo() {
  rcbc::rl::TrainerConfig config;
  config.seed = 4;
  config.policy.hidden_sizes = {16};
  config.ppo.steps_per_iteration = 512;
  config.ppo.minibatch_size = 64;
  config.ppo.epochs = 2;
  return config;
}

}  // namespace

TEST(MujocoDivergence, OverflowWithinAStepEndsTheEpisodeWithFiniteValues) {
  const std::string model = overflowingDoublePendulum();
  rcbc::envs::InvertedDoublePendulumEnv env(model);
  rcbc::Rng rng(1);
  Step s;
  for (int episode = 1; episode <= 3; ++episode) {
    env.reset(rng, s);
    ASSERT_TRUE(s.observation.allFinite());
    env.step(Eigen::VectorXd::Constant(1, 0.3), s);
    EXPECT_TRUE(s.diverged);
    EXPECT_TRUE(s.terminated);
    EXPECT_TRUE(s.observation.allFinite()) << s.observation.transpose();
    EXPECT_EQ(s.reward, 0.0);
    for (double m : s.metrics) EXPECT_TRUE(std::isfinite(m));
    EXPECT_EQ(env.divergenceCount(), episode);
  }
  fs::remove(model);
}

TEST(MujocoDivergence, TrainingCountsDivergencesAndGoesOn) {
  const std::string model = unlimitedMotorPendulum();
  auto env = rcbc::envs::makeEnv("inverted_pendulum", {{"model", model}}, RCBC_SOURCE_DIR);
  const auto& pendulum = dynamic_cast<const rcbc::envs::MujocoPendulumEnv&>(*env);
  rcbc::rl::Trainer trainer(*env, smallPpo());
  long counted = 0;
  int finished = 0;
  for (int it = 1; it <= 4; ++it) {
    const rcbc::rl::IterationStats s = trainer.iterate();
    EXPECT_EQ(s.iteration, it);
    counted += s.divergences;
    finished += s.episodes;
    EXPECT_LE(s.divergences, s.episodes + 1);  // each ends an episode (the last may span iterations)
    EXPECT_TRUE(std::isfinite(s.mean_episode_return)) << "iteration " << it;
    EXPECT_TRUE(std::isfinite(s.policy_loss) && std::isfinite(s.value_loss)) << "iteration " << it;
    for (double m : s.metric_means) EXPECT_TRUE(std::isfinite(m)) << "iteration " << it;
  }
  EXPECT_EQ(counted, pendulum.divergenceCount());
  EXPECT_GT(counted, 0) << "the model did not diverge: the test provokes nothing";
  EXPECT_LT(counted, finished) << "every episode diverged: no mix of failed and normal episodes";
  EXPECT_TRUE(trainer.policy().parameters().allFinite());
  fs::remove(model);
}

TEST(MujocoDivergence, TrainingOnAnOverflowingModelStaysFinite) {
  // Every episode diverges at its first step with NaN inside MuJoCo; the run must not turn
  // its network into NaN (which would end it with a "non-finite action" error).
  const std::string model = overflowingDoublePendulum();
  auto env = rcbc::envs::makeEnv("inverted_double_pendulum", {{"model", model}}, RCBC_SOURCE_DIR);
  rcbc::rl::Trainer trainer(*env, smallPpo());
  for (int it = 1; it <= 2; ++it) {
    const rcbc::rl::IterationStats s = trainer.iterate();
    EXPECT_EQ(s.divergences, 512);
    EXPECT_EQ(s.episodes, 512);
    EXPECT_EQ(s.mean_episode_return, 0.0);
  }
  EXPECT_TRUE(trainer.policy().parameters().allFinite());
  fs::remove(model);
}
