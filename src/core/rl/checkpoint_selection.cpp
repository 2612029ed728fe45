#include "rcbc/rl/checkpoint_selection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "rcbc/metrics/smoothness.h"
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
  round.results = evaluateAtAlphas(trainer.policy(), alphas, [&] {
    return trainer.evaluate(trainer.env(), episodes, seed, max_steps, true);
  });
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    round.returns.push_back(round.results[k].meanReturn());
    round.thresholds.push_back(trainer.evaluationThreshold(alphas[k]));
  }
  round.score = evaluationScore(round.returns, round.thresholds);
  for (const EvaluationResult& r : round.results) round.smoothness.push_back(lapSteeringSmoothness(r));
  return round;
}

double lapSteeringSmoothness(const EvaluationResult& result, double sample_rate_hz) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const auto& names = result.metric_names;
  const auto steering = std::find(names.begin(), names.end(), "steering");
  const auto laps = std::find(names.begin(), names.end(), "laps_completed");
  if (steering == names.end() || laps == names.end() || result.metric_traces.empty()) return kNaN;
  const auto& trace = result.metric_traces.front()[static_cast<std::size_t>(steering - names.begin())];
  const auto& lap_trace = result.metric_traces.front()[static_cast<std::size_t>(laps - names.begin())];
  std::vector<double> lap;
  for (std::size_t t = 0; t < trace.size(); ++t) {
    lap.push_back(trace[t]);
    if (t < lap_trace.size() && lap_trace[t] >= 1.0) break;
  }
  return lap.size() < 2 ? kNaN : metrics::windowedCapsSmoothness(lap, sample_rate_hz);
}

bool smoothnessKeepsOrder(const std::vector<double>& alphas, const std::vector<double>& smoothness,
                          double tolerance) {
  if (alphas.size() != smoothness.size())
    throw std::invalid_argument("smoothnessKeepsOrder: needs one smoothness per alpha");
  std::vector<std::size_t> order(alphas.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return alphas[a] < alphas[b]; });
  double previous = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k : order) {
    if (!std::isfinite(smoothness[k])) continue;
    if (std::isfinite(previous) && smoothness[k] < (1.0 - tolerance) * previous) return false;
    previous = smoothness[k];
  }
  return true;
}

bool BestCheckpointRule::offer(const EvaluationRound& round) {
  const bool keeps_order = round.smoothness.size() != round.alphas.size() ||
                           smoothnessKeepsOrder(round.alphas, round.smoothness, sm_step_tolerance_);
  if (any() &&
      (round.score < best_score_ || (round.score == best_score_ && best_keeps_order_ && !keeps_order)))
    return false;
  best_iteration_ = round.iteration;
  best_score_ = round.score;
  best_keeps_order_ = keeps_order;
  return true;
}

}  // namespace rcbc::rl
