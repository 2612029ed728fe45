#pragma once
// Which checkpoint drives: a periodic deterministic evaluation and one rule for every method.
// SB3's EvalCallback keeps the checkpoint with the best mean evaluation return; here a method
// with a reward threshold (RCBC) counts each alpha's return only up to that alpha's R_hat,
// because past it return is not what the method optimises (it trades it for imitation), and
// ties go to the later checkpoint, which has had more training. So PPO and Constrain2 keep
// their best-return checkpoint, and RCBC its latest one that meets R_hat at every evaluated
// alpha (or, if none does yet, the one nearest to meeting them). Among rounds of the same score,
// one whose steering roughness keeps the trade-off's order across its alphas (lapSteeringSmoothness
// never falling by more than the tolerance from one alpha to the next) goes before one that does
// not: with one alpha, or an env without steering, every round keeps it, so only an
// alpha-conditioned TORCS run is affected.
#include <cstdint>
#include <vector>

#include "rcbc/rl/evaluation.h"

namespace rcbc::rl {

class Trainer;

struct EvaluationRound {
  int iteration = 0;
  std::vector<double> alphas;      // the policy input's alpha of each entry
  std::vector<double> returns;     // mean deterministic return at each alpha
  std::vector<double> thresholds;  // R_hat at each alpha; +inf for a method without one
  std::vector<EvaluationResult> results;
  std::vector<double> smoothness;  // lapSteeringSmoothness at each alpha (NaN: not measured)
  double score = 0.0;              // mean over alphas of min(return, threshold)
};

// CAPS Sm (Hann-windowed, metrics::windowedCapsSmoothness) of the first episode's steering over
// its first lap, as the driving report measures a drive: the env's "steering" metric of every
// step up to the one whose "laps_completed" first reaches 1 (the whole episode without a lap).
// NaN for an env without those metrics or an episode of fewer than 2 steps.
double lapSteeringSmoothness(const EvaluationResult& result, double sample_rate_hz = 50.0);

// True when, taken in increasing alpha, no finite smoothness falls below (1 - tolerance) times
// the one at the alpha before it (NaN entries are left out).
bool smoothnessKeepsOrder(const std::vector<double>& alphas, const std::vector<double>& smoothness,
                          double tolerance);

// mean_i min(returns[i], thresholds[i]); std::invalid_argument for empty or unequal lists.
double evaluationScore(const std::vector<double>& returns, const std::vector<double>& thresholds);

// Deterministic episodes of the trainer's policy at each alpha (the trainer's alpha is restored
// after), on the trainer's own env 0 (its training episode in progress is abandoned).
EvaluationRound evaluateTrainer(Trainer& trainer, const std::vector<double>& alphas, int episodes,
                                std::uint64_t seed, int max_steps);

// Remembers the best round so far; offer() is true when `round` is the new best (score >= best:
// a tie goes to the later round).
class BestCheckpointRule {
 public:
  // sm_step_tolerance: the largest fall of the steering's Sm from one alpha to the next that a
  // round may show and still keep the order (the trade-off's target: 10 %).
  explicit BestCheckpointRule(double sm_step_tolerance = 0.1) : sm_step_tolerance_(sm_step_tolerance) {}
  bool offer(const EvaluationRound& round);
  bool any() const { return best_iteration_ > 0; }
  int bestIteration() const { return best_iteration_; }
  double bestScore() const { return best_score_; }

 private:
  double sm_step_tolerance_;
  int best_iteration_ = 0;
  double best_score_ = 0.0;
  bool best_keeps_order_ = false;
};

}  // namespace rcbc::rl
