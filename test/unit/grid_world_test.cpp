#include "rcbc/envs/grid_world.h"

#include <gtest/gtest.h>

using namespace rcbc::envs;

namespace {
GridWorldLayout shippedLayout() {
  return GridWorldLayout::fromFile(RCBC_SOURCE_DIR "/config/gridworld/two_doors.txt");
}

std::string shippedDemoMoves() { return readMovesFile(RCBC_SOURCE_DIR "/config/gridworld/demo_path.txt"); }

// Plays the moves; returns the total reward and the final cell.
std::pair<double, GridCell> play(GridWorld& env, const std::string& moves, Step& step) {
  rcbc::Rng rng(1);
  env.reset(rng, step);
  double total = 0;
  for (int a : GridWorld::parseMoves(moves)) {
    EXPECT_FALSE(step.done());
    env.step(Eigen::VectorXd::Constant(1, a), step);
    total += step.reward;
  }
  return {total, env.position()};
}
}  // namespace

TEST(GridWorld, ShippedLayoutHasTheTwoDoorsAndGoals) {
  const auto layout = shippedLayout();
  EXPECT_EQ(layout.width, 10);
  EXPECT_EQ(layout.height, 10);
  EXPECT_EQ(layout.start, (GridCell{0, 0}));
  EXPECT_DOUBLE_EQ(layout.goal_reward.at(layout.index({9, 9})), 100.0);
  EXPECT_DOUBLE_EQ(layout.goal_reward.at(layout.index({9, 0})), 50.0);
  int wall_cells = 0;
  for (int y = 0; y < 10; ++y) wall_cells += layout.isWall({4, y});
  EXPECT_EQ(wall_cells, 8);
  EXPECT_FALSE(layout.isWall({4, 5}));  // lower door
  EXPECT_FALSE(layout.isWall({4, 8}));  // upper door
}

TEST(GridWorld, DemonstrationPassesTheLowerDoorAndEndsAtFifty) {
  GridWorld env(shippedLayout());
  Step step;
  const auto [total, cell] = play(env, shippedDemoMoves(), step);
  EXPECT_DOUBLE_EQ(total, 50.0);
  EXPECT_EQ(cell, (GridCell{9, 0}));
  EXPECT_TRUE(step.terminated);
  EXPECT_EQ(step.discrete_state, 9);
  EXPECT_DOUBLE_EQ(step.observation.sum(), 1.0);
  EXPECT_DOUBLE_EQ(step.observation[9], 1.0);
}

TEST(GridWorld, DemonstrateMovesRecordsThePairsUpToTheGoal) {
  GridWorld env(shippedLayout());
  const auto demo = demonstrateMoves(env, shippedDemoMoves());
  EXPECT_EQ(demo.size(), 19);
  EXPECT_EQ(demo.numEpisodes(), 1);
  EXPECT_DOUBLE_EQ(demo.observations()(0, 0), 1.0);  // the first observation is the start cell
  EXPECT_DOUBLE_EQ(demo.actions()(0, 0), GridWorld::kRight);
  EXPECT_DOUBLE_EQ(demo.rewards().back(), 50.0);
  EXPECT_THROW(demonstrateMoves(env, "RRR"), std::runtime_error);
}

TEST(GridWorld, UpperDoorRouteReachesHundredInEighteenSteps) {
  GridWorld env(shippedLayout());
  Step step;
  const auto [total, cell] = play(env, "UUUUUUUURRRRRRRRRU", step);
  EXPECT_DOUBLE_EQ(total, 100.0);
  EXPECT_EQ(cell, (GridCell{9, 9}));
  EXPECT_TRUE(step.terminated);
}

TEST(GridWorld, WallsAndEdgesBlockAndTheStepLimitTruncates) {
  GridWorld env(shippedLayout());
  Step step;
  auto [total, cell] = play(env, "RRRRL", step);  // the 4th R hits the wall at (4,0)
  EXPECT_EQ(cell, (GridCell{2, 0}));
  std::tie(total, cell) = play(env, "DL", step);
  EXPECT_EQ(cell, (GridCell{0, 0}));
  rcbc::Rng rng(0);
  env.reset(rng, step);
  for (int i = 0; i < env.layout().step_limit; ++i) {
    ASSERT_FALSE(step.done());
    env.step(Eigen::VectorXd::Constant(1, GridWorld::kLeft), step);
  }
  EXPECT_TRUE(step.truncated);
  EXPECT_FALSE(step.terminated);
}

TEST(GridWorld, RejectsBadActionsAndLayouts) {
  GridWorld env(shippedLayout());
  Step step;
  rcbc::Rng rng(0);
  env.reset(rng, step);
  EXPECT_THROW(env.step(Eigen::VectorXd::Constant(1, std::nan("")), step), std::invalid_argument);
  EXPECT_THROW(env.step(Eigen::VectorXd::Constant(1, 7), step), std::invalid_argument);
  EXPECT_THROW(GridWorld::parseMoves("RX"), std::invalid_argument);
  EXPECT_THROW(GridWorldLayout::fromText("map\nS..\n..A\n"), std::runtime_error);  // goal without a line
  EXPECT_THROW(GridWorldLayout::fromText("goal A 1\nmap\n...\n..A\n"), std::runtime_error);  // no start
  EXPECT_THROW(GridWorldLayout::fromText("goal A 1\nmap\nS..\n.A\n"), std::runtime_error);   // ragged
  try {
    GridWorldLayout::fromFile("/nonexistent/layout.txt");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/layout.txt"), std::string::npos);
  }
}
