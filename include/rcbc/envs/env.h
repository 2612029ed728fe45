#pragma once
// The environment interface every learner drives: Grid-World, the MuJoCo pendulums and TORCS.
// Hot path: step() writes into a caller-owned Step, so a rollout allocates nothing per step.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "rcbc/common/random.h"

namespace rcbc::envs {

struct Space {
  enum class Kind { Box, Discrete };
  Kind kind = Kind::Box;
  int size = 0;          // Box: dimension; Discrete: number of actions (the action is 1 element)
  Eigen::VectorXd low;   // Box only (may be -inf / +inf)
  Eigen::VectorXd high;  // Box only

  static Space box(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
    return Space{Kind::Box, static_cast<int>(lo.size()), lo, hi};
  }
  static Space discrete(int n) { return Space{Kind::Discrete, n, {}, {}}; }
  // Dimension of the vector passed to step(): 1 for Discrete (the action index as a double).
  int vectorSize() const { return kind == Kind::Discrete ? 1 : size; }
  // Same kind, size and (Box) bounds.
  bool sameAs(const Space& other) const {
    if (kind != other.kind || size != other.size) return false;
    return kind == Kind::Discrete ||
           (low.size() == other.low.size() && (low.array() == other.low.array()).all() &&
            (high.array() == other.high.array()).all());
  }
};

struct Step {
  Eigen::VectorXd observation;  // observation after the step
  double reward = 0.0;
  bool terminated = false;      // a terminal state of the MDP (no bootstrapping)
  bool truncated = false;       // time limit or external stop (bootstrap from the value)
  bool diverged = false;        // simulator failure (e.g. MuJoCo reset its data); also terminated
  int discrete_state = -1;      // index of the state for tabular quantities, -1 if not discrete
  std::vector<double> metrics;  // one value per metricNames() entry, after the step

  bool done() const { return terminated || truncated; }
};

class Env {
 public:
  virtual ~Env() = default;

  virtual Space observationSpace() const = 0;
  virtual Space actionSpace() const = 0;
  // Behaviour metrics reported per step (e.g. "cart_x", "distance_to_target").
  virtual std::vector<std::string> metricNames() const { return {}; }

  // Starts an episode; the RNG drives reset noise. Fills step.observation (and
  // discrete_state/metrics); reward = 0 and the flags false.
  virtual void reset(Rng& rng, Step& step) = 0;
  // Applies one action (Space::vectorSize() elements). A non-finite action throws
  // std::invalid_argument naming the environment.
  virtual void step(const Eigen::VectorXd& action, Step& step) = 0;
  // Number of discrete states for tabular methods (0: not discrete).
  virtual int numDiscreteStates() const { return 0; }
  virtual std::string name() const = 0;
};

}  // namespace rcbc::envs
