// Grid-World learning tests (paper section 4.1, Figure 2) on the shipped layout
// config/gridworld/two_doors.txt and demonstration config/gridworld/demo_path.txt, with the
// trainer settings of config/experiments/gridworld.yaml. Each test trains one seed and checks
// the greedy path: which door it passes first and which goal it ends at.
// Budget: the experiment's 150 iterations x 512 steps (about 1.2 s of CPU per test). The
// configuration is the experiment's, so its 5-seed runs (scripts/plot_results results/gridworld) are
// the calibration: the outcome each test asserts is the one seen on the seeds noted per test
// (build with -DRCBC_SEED_OFFSET=k to re-run on other seeds).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "rcbc/envs/grid_world.h"
#include "rcbc/rl/trainer.h"
#include "seed_offset.h"

using rcbc::envs::GridCell;
using rcbc::envs::GridWorld;
using rcbc::envs::GridWorldLayout;
using rcbc::rl::Trainer;
using rcbc::rl::TrainerConfig;

namespace {

const std::string kLayout = std::string(RCBC_SOURCE_DIR) + "/config/gridworld/two_doors.txt";
const std::string kDemo = std::string(RCBC_SOURCE_DIR) + "/config/gridworld/demo_path.txt";
constexpr GridCell kUpperDoor{4, 8};
constexpr GridCell kLowerDoor{4, 5};
constexpr int kIterations = 150;

// config/experiments/gridworld.yaml, "common" (keep the two in step).
TrainerConfig gridConfig(const std::string& algorithm, double alpha, std::uint64_t seed) {
  TrainerConfig cfg;
  cfg.algorithm = algorithm;
  cfg.seed = seed + RCBC_SEED_OFFSET;
  cfg.policy.hidden_sizes = {64};
  cfg.policy.normalize_observations = false;
  cfg.ppo.steps_per_iteration = 512;
  cfg.ppo.minibatch_size = 64;
  cfg.ppo.epochs = 4;
  cfg.ppo.learning_rate = 3e-3;
  cfg.ppo.gamma = 0.96;
  cfg.ppo.gae_lambda = 0.95;
  cfg.ppo.entropy_coef = 0.03;
  cfg.rcbc.alpha = alpha;
  cfg.rcbc.r_max = 49.96;  // 100 * 0.96^17: discounted return of the 18-step shortest path
  cfg.rcbc.estimate = rcbc::rl::ConstraintEstimate::DiscountedEpisodeReturn;
  cfg.rcbc.multiplier = rcbc::rl::MultiplierKind::Tabular;
  cfg.rcbc.lagrange.initial = 10.0;
  cfg.rcbc.lagrange.learning_rate = 10.0;
  cfg.rcbc.bc_label_smoothing = 0.05;
  return cfg;
}

struct Outcome {
  std::string door;  // first door passed: "upper", "lower" or "none"
  double reward = 0.0;
  std::vector<int> path;
};

std::string describe(const Outcome& o) {
  std::string s = o.door + " door, return " + std::to_string(o.reward) + ", path";
  for (int c : o.path) s += " " + std::to_string(c);
  return s;
}

Outcome train(const std::string& algorithm, double alpha, std::uint64_t seed) {
  GridWorld env(GridWorldLayout::fromFile(kLayout));
  GridWorld demo_env(GridWorldLayout::fromFile(kLayout));
  const auto demos = rcbc::envs::demonstrateMoves(demo_env, rcbc::envs::readMovesFile(kDemo));
  Trainer trainer(env, gridConfig(algorithm, alpha, seed), &demos);
  for (int i = 0; i < kIterations; ++i) trainer.iterate();
  GridWorld eval_env(GridWorldLayout::fromFile(kLayout));
  const auto result = trainer.evaluate(eval_env, 1, 7, 60);
  Outcome o;
  o.path = result.paths.at(0);
  o.reward = result.returns.at(0);
  o.door = "none";
  const auto& layout = eval_env.layout();
  for (int s : o.path) {
    if (s == layout.index(kUpperDoor)) {
      o.door = "upper";
      break;
    }
    if (s == layout.index(kLowerDoor)) {
      o.door = "lower";
      break;
    }
  }
  std::printf("%s\n", describe(o).c_str());
  return o;
}

}  // namespace

TEST(GridWorldLearningTest, LayoutHasTheDoorsTheTestsLookFor) {
  const auto layout = GridWorldLayout::fromFile(kLayout);
  EXPECT_FALSE(layout.isWall(kUpperDoor));
  EXPECT_FALSE(layout.isWall(kLowerDoor));
  for (int y = 0; y < layout.height; ++y) {
    if (y != kUpperDoor.y && y != kLowerDoor.y) {
      EXPECT_TRUE(layout.isWall({4, y})) << "y " << y;
    }
  }
}

TEST(GridWorldLearningTest, PpoPassesTheUpperDoorToTheLargeGoal) {
  // Seen: upper door, +100 in 18 steps on seeds 1-5.
  const Outcome o = train("ppo", 0.8, 1);
  EXPECT_EQ(o.door, "upper") << describe(o);
  EXPECT_EQ(o.reward, 100.0) << describe(o);
}

TEST(GridWorldLearningTest, RcbcAlpha04FollowsTheDemonstrationToTheSmallGoal) {
  // Seen: the demonstration's 19 steps exactly, +50, on seeds 1-5.
  const Outcome o = train("rcbc", 0.4, 1);
  EXPECT_EQ(o.door, "lower") << describe(o);
  EXPECT_EQ(o.reward, 50.0) << describe(o);
}

TEST(GridWorldLearningTest, RcbcAlpha08PassesTheLowerDoorThenReachesTheLargeGoal) {
  // Seen: lower door, leaves the demonstration after 11 steps at (5,4), +100 in 20 steps, on
  // seeds 1-4; seed 5 took the upper door (+100).
  const Outcome o = train("rcbc", 0.8, 1);
  EXPECT_EQ(o.door, "lower") << describe(o);
  EXPECT_EQ(o.reward, 100.0) << describe(o);
}
