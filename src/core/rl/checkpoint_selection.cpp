#include "rcbc/rl/checkpoint_selection.h"

#include <algorithm>
#include <stdexcept>

#include "rcbc/rl/trainer.h"

namespace rcbc::rl {

double evaluationScore(const std::vector<double>& returns, const std::vector<double>& thresholds) {
  if (returns.empty() || returns.size() != thresholds.size())
    throw std::invalid_argument("evaluationScore: needs one threshold per return, and at least one");
  double sum = 0.0;
  for (std::size_t i = 0; i < returns.size(); ++i) sum += std::min(returns[i], thresholds[i]);
  return sum / static_cast<double>(returns.size());
}

EvaluationRound evaluateTrainer(Trainer& trainer, const std::vector<double>& alphas, int episodes,
                                std::uint64_t seed, int max_steps) {
  EvaluationRound round;
  round.iteration = trainer.iteration();
  round.alphas = alphas;
  round.results = evaluateAtAlphas(
      trainer.policy(), alphas, [&] { return trainer.evaluate(trainer.env(), episodes, seed, max_steps); });
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    round.returns.push_back(round.results[k].meanReturn());
    round.thresholds.push_back(trainer.evaluationThreshold(alphas[k]));
  }
  round.score = evaluationScore(round.returns, round.thresholds);
  return round;
}

bool BestCheckpointRule::offer(const EvaluationRound& round) {
  if (any() && round.score < best_score_) return false;
  best_iteration_ = round.iteration;
  best_score_ = round.score;
  return true;
}

}  // namespace rcbc::rl
