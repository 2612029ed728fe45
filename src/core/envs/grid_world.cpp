#include "rcbc/envs/grid_world.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rcbc::envs {

namespace {
[[noreturn]] void fail(const std::string& origin, int line, const std::string& what) {
  throw std::runtime_error("Grid-World layout " + origin + ":" + std::to_string(line) + ": " + what);
}
}  // namespace

GridWorldLayout GridWorldLayout::fromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("Grid-World layout " + path + ": cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  return fromText(text.str(), path);
}

GridWorldLayout GridWorldLayout::fromText(const std::string& text, const std::string& origin) {
  GridWorldLayout layout;
  std::map<char, double> goal_letters;
  std::vector<std::string> rows;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool in_map = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || (!in_map && line[0] == '#')) continue;
    if (in_map) {
      rows.push_back(line);
      continue;
    }
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "map") {
      in_map = true;
    } else if (key == "step_reward") {
      if (!(words >> layout.step_reward) || !std::isfinite(layout.step_reward))
        fail(origin, number, "bad step_reward");
    } else if (key == "step_limit") {
      if (!(words >> layout.step_limit) || layout.step_limit <= 0)
        fail(origin, number, "step_limit must be a positive integer");
    } else if (key == "goal") {
      std::string letter;
      double reward = 0;
      if (!(words >> letter >> reward) || letter.size() != 1 || letter[0] < 'A' || letter[0] > 'Z' ||
          !std::isfinite(reward)) {
        fail(origin, number, "expected 'goal <A-Z> <reward>'");
      }
      goal_letters[letter[0]] = reward;
    } else {
      fail(origin, number, "unknown key '" + key + "' (expected step_reward, step_limit, goal or map)");
    }
  }
  if (rows.empty()) fail(origin, number, "no 'map' section");
  layout.height = static_cast<int>(rows.size());
  layout.width = static_cast<int>(rows[0].size());
  layout.wall.assign(layout.width * layout.height, false);
  bool have_start = false;
  for (int r = 0; r < layout.height; ++r) {
    const int map_line = number - layout.height + r + 1;
    if (static_cast<int>(rows[r].size()) != layout.width) fail(origin, map_line, "map rows differ in length");
    const int y = layout.height - 1 - r;  // the first map row is the top
    for (int x = 0; x < layout.width; ++x) {
      const char c = rows[r][x];
      const GridCell cell{x, y};
      if (c == '#') {
        layout.wall[layout.index(cell)] = true;
      } else if (c == 'S') {
        if (have_start) fail(origin, map_line, "more than one start cell 'S'");
        layout.start = cell;
        have_start = true;
      } else if (c >= 'A' && c <= 'Z') {
        if (!goal_letters.count(c))
          fail(origin, map_line, std::string("goal '") + c + "' has no 'goal' line");
        layout.goal_reward[layout.index(cell)] = goal_letters[c];
      } else if (c != '.') {
        fail(origin, map_line, std::string("unknown map character '") + c + "'");
      }
    }
  }
  if (!have_start) fail(origin, number, "no start cell 'S'");
  if (layout.goal_reward.empty()) fail(origin, number, "no goal cell");
  return layout;
}

GridWorld::GridWorld(GridWorldLayout layout) : layout_(std::move(layout)), position_(layout_.start) {}

Space GridWorld::observationSpace() const {
  const int n = numDiscreteStates();
  return Space::box(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n));
}

void GridWorld::observe(Step& step) const {
  step.observation.setZero(numDiscreteStates());
  step.discrete_state = layout_.index(position_);
  step.observation[step.discrete_state] = 1.0;
  step.metrics.resize(3);
  step.metrics[0] = position_.x;
  step.metrics[1] = position_.y;
}

void GridWorld::reset(Rng& /*rng: the start is fixed*/, Step& step) {
  position_ = layout_.start;
  steps_ = 0;
  step.reward = 0.0;
  step.terminated = step.truncated = step.diverged = false;
  observe(step);
  step.metrics[2] = 0.0;
}

void GridWorld::step(const Eigen::VectorXd& action, Step& step) {
  if (action.size() != 1 || !std::isfinite(action[0])) {
    throw std::invalid_argument("gridworld: action must be one finite action index");
  }
  const int a = static_cast<int>(std::lround(action[0]));
  if (a < 0 || a > 3)
    throw std::invalid_argument("gridworld: action index must be 0..3, got " + std::to_string(a));
  static constexpr int kDx[4] = {0, 0, -1, 1};
  static constexpr int kDy[4] = {1, -1, 0, 0};
  const GridCell next{position_.x + kDx[a], position_.y + kDy[a]};
  if (layout_.inside(next) && !layout_.isWall(next)) position_ = next;
  ++steps_;
  step.reward = layout_.step_reward;
  step.terminated = step.truncated = step.diverged = false;
  double goal = 0.0;
  const auto it = layout_.goal_reward.find(layout_.index(position_));
  if (it != layout_.goal_reward.end()) {
    goal = it->second;
    step.reward += goal;
    step.terminated = true;
  } else if (steps_ >= layout_.step_limit) {
    step.truncated = true;
  }
  observe(step);
  step.metrics[2] = goal;
}

std::vector<int> GridWorld::parseMoves(const std::string& moves) {
  std::vector<int> actions;
  for (char c : moves) {
    switch (c) {
      case 'U':
        actions.push_back(kUp);
        break;
      case 'D':
        actions.push_back(kDown);
        break;
      case 'L':
        actions.push_back(kLeft);
        break;
      case 'R':
        actions.push_back(kRight);
        break;
      case ' ':
      case '\t':
      case '\n':
      case '\r':
        break;
      default:
        throw std::invalid_argument(std::string("Grid-World moves: unknown move '") + c +
                                    "' (use U, D, L, R)");
    }
  }
  return actions;
}

char GridWorld::moveLetter(int action) { return "UDLR"[action & 3]; }

std::string readMovesFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("Grid-World moves " + path + ": cannot open the file");
  std::string line, moves;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') moves += line;
  }
  return moves;
}

data::DemonstrationDataset demonstrateMoves(GridWorld& env, const std::string& moves) {
  data::DemonstrationDataset demo(env.observationSpace().size, 1);
  Step step;
  Rng rng(0);
  env.reset(rng, step);
  for (int a : GridWorld::parseMoves(moves)) {
    const Eigen::VectorXd observation = step.observation;
    env.step(Eigen::VectorXd::Constant(1, a), step);
    demo.add(observation, Eigen::VectorXd::Constant(1, a), step.reward, step.done());
    if (step.done()) break;
  }
  if (!step.terminated) throw std::runtime_error("Grid-World moves '" + moves + "' do not reach a goal");
  return demo;
}

}  // namespace rcbc::envs
