#pragma once
// Lagrange multipliers lambda >= 0 for a constraint C >= 0 (C = E[Q] - R_hat in RCBC).
// lambda rises while the constraint is violated (C < 0), falls while it holds (C > 0) and is
// floored at 0. One multiplier (global) or one per discrete state (tabular, index =
// Step::discrete_state) share this class; the continuous lambda(s) network is
// StateMultiplierNetwork below.
//
// Update rules:
//  - Gradient: projected gradient descent on the Lagrangian, lambda <- max(0, lambda - lr * C)
//    (OmniSafe style). The caller passes C already divided by its scale (see
//    ConstraintNormalization in trainer.h), so lr means "lambda change per unit of relative
//    violation" whatever the reward scale.
//  - Pid: the PID Lagrangian of Stooke, Achiam & Abbeel (2020) on the violation e = -C:
//    I <- max(0, I + ki * e); D = kd * max(0, e - e_prev); lambda = max(0, initial + kp * e + I + D).
//    The integral term plays the role of the plain gradient step (ki == lr), kp reacts at once
//    and damps the overshoot, kd anticipates a growing violation.
#include <string>
#include <vector>

namespace rcbc::nn {
class Checkpoint;
}

namespace rcbc::rl {

enum class MultiplierUpdate { Gradient, Pid };
MultiplierUpdate multiplierUpdateFromString(const std::string& name);  // "gradient" | "pid"
std::string toString(MultiplierUpdate update);

struct LagrangeConfig {
  MultiplierUpdate update = MultiplierUpdate::Gradient;
  double initial = 1.0;                  // lambda before any update (1: equal weights 1/2, 1/2 in Eq. 6)
  double learning_rate = 0.05;           // Gradient rule
  double kp = 0.0, ki = 0.05, kd = 0.0;  // Pid rule
  double max_value = 1e4;                // numeric guard only
};

class LagrangeMultiplier {
 public:
  LagrangeMultiplier() : LagrangeMultiplier(1, LagrangeConfig{}) {}
  // num_states = 1: a single global lambda; > 1: one lambda per discrete state.
  LagrangeMultiplier(int num_states, const LagrangeConfig& config);

  int numStates() const { return static_cast<int>(lambda_.size()); }
  // state is ignored (clamped to 0) for a global multiplier; out of range throws std::out_of_range.
  double value(int state = 0) const;
  const std::vector<double>& values() const { return lambda_; }
  double mean() const;

  // One update with the (normalised) constraint value of one state.
  void update(double constraint, int state = 0);
  // Tabular update: constraint[s] for the states with count[s] > 0; other states keep their lambda.
  void update(const std::vector<double>& constraint, const std::vector<int>& count);
  void reset();  // back to the initial value, PID state cleared

  const LagrangeConfig& config() const { return config_; }
  void setConfig(const LagrangeConfig& config) { config_ = config; }

  void save(nn::Checkpoint& checkpoint, const std::string& prefix) const;
  void load(const nn::Checkpoint& checkpoint, const std::string& prefix);  // sizes must match
  // load() when the checkpoint holds a table of this size (another layout keeps this one); returns whether.
  bool loadIfSameSize(const nn::Checkpoint& checkpoint, const std::string& prefix);

 private:
  LagrangeConfig config_;
  std::vector<double> lambda_;
  std::vector<double> integral_;
  std::vector<double> previous_error_;
};

}  // namespace rcbc::rl
