#pragma once
// Two tiny environments for the rl/rcbc tests (real Env implementations, cheap to step) and
// demonstrations in each.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rcbc/data/demonstration_dataset.h"
#include "rcbc/envs/env.h"
#include "rcbc/nn/distributions.h"

namespace rcbc::test {

// 1-D target reaching: x' = clip(x + 0.2 a, -2, 2), reward -|x' - 0.5|, 40 steps (truncated),
// x0 ~ U(-1, 1). Random policy: about -30; moving to the target and staying: about -3.
class TargetReachEnv : public envs::Env {
 public:
  envs::Space observationSpace() const override {
    return envs::Space::box(Eigen::VectorXd::Constant(1, -2.0), Eigen::VectorXd::Constant(1, 2.0));
  }
  envs::Space actionSpace() const override {
    return envs::Space::box(Eigen::VectorXd::Constant(1, -1.0), Eigen::VectorXd::Constant(1, 1.0));
  }
  std::vector<std::string> metricNames() const override { return {"distance_to_target"}; }
  void reset(Rng& rng, envs::Step& step) override {
    x_ = 2.0 * nn::uniform01(rng) - 1.0;
    t_ = 0;
    fill(step, 0.0);
  }
  void step(const Eigen::VectorXd& action, envs::Step& step) override {
    if (action.size() != 1 || !std::isfinite(action[0]))
      throw std::invalid_argument("TargetReachEnv: bad action");
    x_ = std::clamp(x_ + 0.2 * action[0], -2.0, 2.0);
    ++t_;
    fill(step, -std::abs(x_ - 0.5));
    step.truncated = t_ >= 40;
  }
  std::string name() const override { return "target_reach"; }

 private:
  void fill(envs::Step& step, double reward) const {
    step.observation.resize(1);
    step.observation[0] = x_;
    step.reward = reward;
    step.terminated = step.truncated = step.diverged = false;
    step.discrete_state = -1;
    step.metrics.assign(1, std::abs(x_ - 0.5));
  }
  double x_ = 0.0;
  int t_ = 0;
};

// Five cells in a row, one-hot observation, actions 0 left and 1 right, start in the middle.
class CellRowEnv : public envs::Env {
 public:
  static constexpr int kCells = 5;
  envs::Space observationSpace() const override {
    return envs::Space::box(Eigen::VectorXd::Zero(kCells), Eigen::VectorXd::Ones(kCells));
  }
  envs::Space actionSpace() const override { return envs::Space::discrete(2); }
  std::vector<std::string> metricNames() const override { return {"cell"}; }
  int numDiscreteStates() const override { return kCells; }
  void reset(Rng&, envs::Step& step) override {
    cell_ = 2;
    t_ = 0;
    fill(step, 0.0);
  }
  static Eigen::VectorXd oneHot(int cell) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(kCells);
    v[cell] = 1.0;
    return v;
  }

 protected:
  // Moves one cell (action 0 or 1) and counts the step.
  void move(const Eigen::VectorXd& action) {
    if (action.size() != 1 || !(action[0] == 0.0 || action[0] == 1.0)) {
      throw std::invalid_argument(name() + ": action must be 0 or 1");
    }
    cell_ += action[0] == 1.0 ? 1 : -1;
    ++t_;
  }
  void fill(envs::Step& step, double reward) const {
    step.observation = oneHot(cell_);
    step.reward = reward;
    step.terminated = step.truncated = step.diverged = false;
    step.discrete_state = cell_;
    step.metrics.assign(1, cell_);
  }
  int cell_ = 2;
  int t_ = 0;
};

// Corridor: cell 0 ends the episode with +0.5, cell 4 with +1 (r_max = 1); 20 steps at most.
class CorridorEnv : public CellRowEnv {
 public:
  void step(const Eigen::VectorXd& action, envs::Step& step) override {
    move(action);
    fill(step, cell_ == 0 ? 0.5 : (cell_ == kCells - 1 ? 1.0 : 0.0));
    step.terminated = cell_ == 0 || cell_ == kCells - 1;
    step.truncated = !step.terminated && t_ >= 20;
  }
  std::string name() const override { return "corridor"; }
};

// Line walk: the walls hold, reward 1 in the right-most cell, always 10 steps (truncated).
// Episodes of a fixed length end exactly at an iteration boundary (the resume tests need that).
class LineWalkEnv : public CellRowEnv {
 public:
  void step(const Eigen::VectorXd& action, envs::Step& step) override {
    move(action);
    cell_ = std::clamp(cell_, 0, kCells - 1);
    fill(step, cell_ == kCells - 1 ? 1.0 : 0.0);
    step.truncated = t_ >= 10;
  }
  std::string name() const override { return "line_walk"; }
};

// Four TargetReach episodes from x0 in {-0.9, -0.4, 0.1, 0.9} that move towards the target at
// full speed then hold (what a good TargetReach policy does).
inline data::DemonstrationDataset targetReachDemonstrations() {
  data::DemonstrationDataset d(1, 1);
  for (double x0 : {-0.9, -0.4, 0.1, 0.9}) {
    double x = x0;
    for (int t = 0; t < 40; ++t) {
      const double a = std::clamp((0.5 - x) / 0.2, -1.0, 1.0);
      d.add(Eigen::VectorXd::Constant(1, x), Eigen::VectorXd::Constant(1, a), -std::abs(x - 0.5), t == 39);
      x = std::clamp(x + 0.2 * a, -2.0, 2.0);
    }
  }
  return d;
}

// Five two-step demonstrations in the corridor that go left (towards the small reward).
inline data::DemonstrationDataset corridorLeftDemonstrations() {
  data::DemonstrationDataset d(CorridorEnv::kCells, 1);
  for (int e = 0; e < 5; ++e) {
    d.add(CorridorEnv::oneHot(2), Eigen::VectorXd::Constant(1, 0.0), 0.0, false);
    d.add(CorridorEnv::oneHot(1), Eigen::VectorXd::Constant(1, 0.0), 0.5, true);
  }
  return d;
}

}  // namespace rcbc::test
