#pragma once
// The Grid-World of the paper's section 4.1: a grid with walls, a start cell and goal cells
// that end the episode with their reward. The layout is read from a text file
// (config/gridworld/*.txt) so it can be changed without recompiling.
#include <map>
#include <string>
#include <vector>

#include "rcbc/data/demonstration_dataset.h"
#include "rcbc/envs/env.h"

namespace rcbc::envs {

struct GridCell {
  int x = 0;  // column, 0 = left
  int y = 0;  // row, 0 = bottom
  bool operator==(const GridCell& o) const { return x == o.x && y == o.y; }
};

struct GridWorldLayout {
  int width = 0;
  int height = 0;
  GridCell start;
  std::vector<bool> wall;             // width*height, index y*width + x
  std::map<int, double> goal_reward;  // cell index -> reward, reaching it ends the episode
  double step_reward = 0.0;           // added on every step (a cost when negative)
  int step_limit = 40;                // truncation

  int index(GridCell c) const { return c.y * width + c.x; }
  GridCell cell(int index) const { return {index % width, index / width}; }
  bool inside(GridCell c) const { return c.x >= 0 && c.y >= 0 && c.x < width && c.y < height; }
  bool isWall(GridCell c) const { return wall[index(c)]; }
  bool isGoal(GridCell c) const { return goal_reward.count(index(c)) > 0; }

  // Parses the text format of config/gridworld/two_doors.txt. Throws std::runtime_error
  // naming the file and line on any error.
  static GridWorldLayout fromFile(const std::string& path);
  static GridWorldLayout fromText(const std::string& text, const std::string& origin = "<text>");
};

// Actions: 0 up, 1 down, 2 left, 3 right. Moving into a wall or off the grid stays put.
// Observation: one-hot of the agent's cell (width*height), so a network sees it as a table.
class GridWorld : public Env {
 public:
  enum Action { kUp = 0, kDown = 1, kLeft = 2, kRight = 3 };

  explicit GridWorld(GridWorldLayout layout);

  Space observationSpace() const override;
  Space actionSpace() const override { return Space::discrete(4); }
  std::vector<std::string> metricNames() const override { return {"x", "y", "goal_reward"}; }
  void reset(Rng& rng, Step& step) override;
  void step(const Eigen::VectorXd& action, Step& step) override;
  int numDiscreteStates() const override { return layout_.width * layout_.height; }
  std::string name() const override { return "gridworld"; }

  const GridWorldLayout& layout() const { return layout_; }
  GridCell position() const { return position_; }
  // Parses "RRUD..." into actions; throws std::invalid_argument on another letter.
  static std::vector<int> parseMoves(const std::string& moves);
  static char moveLetter(int action);

 private:
  void observe(Step& step) const;

  GridWorldLayout layout_;
  GridCell position_;
  int steps_ = 0;
};

// Reads a move file (config/gridworld/demo_path.txt: '#' comments, then U/D/L/R letters).
std::string readMovesFile(const std::string& path);

// Plays the moves from a reset and records every (observation, action, reward, done) pair up
// to the first goal. Throws std::runtime_error if the moves never reach a goal.
data::DemonstrationDataset demonstrateMoves(GridWorld& env, const std::string& moves);

}  // namespace rcbc::envs
