#pragma once
// Which checkpoint drives: a periodic deterministic evaluation and one rule for every method.
// SB3's EvalCallback keeps the checkpoint with the best mean evaluation return; here a method
// with a reward threshold (RCBC) counts each alpha's return only up to that alpha's R_hat,
// because past it return is not what the method optimises (it trades it for imitation), and
// ties go to the later checkpoint, which has had more training. So PPO and Constrain2 keep
// their best-return checkpoint, and RCBC its latest one that meets R_hat at every evaluated
// alpha (or, if none does yet, the one nearest to meeting them).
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
  double score = 0.0;  // mean over alphas of min(return, threshold)
};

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
  bool offer(const EvaluationRound& round);
  bool any() const { return best_iteration_ > 0; }
  int bestIteration() const { return best_iteration_; }
  double bestScore() const { return best_score_; }

 private:
  int best_iteration_ = 0;
  double best_score_ = 0.0;
};

}  // namespace rcbc::rl
