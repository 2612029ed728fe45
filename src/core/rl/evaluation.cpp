#include "rcbc/rl/evaluation.h"

#include <limits>

namespace rcbc::rl {

double EvaluationResult::meanReturn() const {
  if (returns.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (double r : returns) s += r;
  return s / static_cast<double>(returns.size());
}

double EvaluationResult::meanLength() const {
  if (lengths.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (int l : lengths) s += l;
  return s / static_cast<double>(lengths.size());
}

std::vector<EvaluationResult> evaluateAtAlphas(Policy& policy, const std::vector<double>& alphas,
                                               const std::function<EvaluationResult()>& evaluate) {
  const double own_alpha = policy.alpha();
  std::vector<EvaluationResult> results;
  for (double alpha : alphas) {
    policy.setAlpha(alpha);
    results.push_back(evaluate());
  }
  policy.setAlpha(own_alpha);
  return results;
}

EvaluationResult evaluatePolicy(const Policy& policy, envs::Env& env, int episodes, std::uint64_t seed,
                                int max_steps, bool record_traces) {
  EvaluationResult result;
  result.metric_names = env.metricNames();
  const std::size_t n_metrics = result.metric_names.size();
  envs::Step step;
  Eigen::MatrixXf input;
  Eigen::VectorXf raw(policy.actionSize());
  Eigen::VectorXd action;
  for (int e = 0; e < episodes; ++e) {
    Rng rng(deriveSeed(seed, static_cast<std::uint64_t>(e)));
    env.reset(rng, step);
    std::vector<int> path{step.discrete_state};
    std::vector<double> metric_sum(n_metrics, 0.0);
    std::vector<std::vector<double>> traces(record_traces ? n_metrics : 0);
    double ret = 0.0;
    int length = 0;
    while (true) {
      policy.makeInputs(step.observation, input);
      double lp = 0, v = 0;
      policy.act(input, rng, true, action, raw, lp, v);
      env.step(action, step);
      ret += step.reward;
      ++length;
      path.push_back(step.discrete_state);
      for (std::size_t k = 0; k < n_metrics && k < step.metrics.size(); ++k) {
        metric_sum[k] += step.metrics[k];
        if (record_traces) traces[k].push_back(step.metrics[k]);
      }
      if (step.diverged) ++result.divergences;
      if (step.done() || (max_steps > 0 && length >= max_steps)) break;
    }
    for (double& m : metric_sum) m /= length;
    result.returns.push_back(ret);
    result.lengths.push_back(length);
    result.metric_means.push_back(std::move(metric_sum));
    if (record_traces) result.metric_traces.push_back(std::move(traces));
    result.paths.push_back(std::move(path));
  }
  return result;
}

}  // namespace rcbc::rl
