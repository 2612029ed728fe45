#include "rcbc/rl/constraint_estimator.h"

#include <cmath>
#include <unordered_map>

#include "rcbc/rl/trainer.h"

namespace rcbc::rl {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The constraint's return of each finished episode, by episode id.
std::unordered_map<long long, double> returnById(const Rollout& rollout, bool discounted) {
  std::unordered_map<long long, double> by_id;
  for (const FinishedEpisode& e : rollout.episodes)
    by_id[e.id] = discounted ? e.discounted_return : e.env_return;
  return by_id;
}

ConstraintReport emptyReport(const Rollout& rollout, double threshold) {
  ConstraintReport report;
  report.threshold = threshold;
  report.pair_constraint.assign(rollout.size(), kNaN);
  return report;
}

}  // namespace

double constraintScale(const RcbcConfig& config, double threshold) {
  double scale = 1.0;
  if (config.normalization == ConstraintNormalization::RMax) scale = std::abs(config.r_max);
  if (config.normalization == ConstraintNormalization::Threshold) scale = std::abs(threshold);
  return scale > 1e-12 ? scale : 1.0;
}

ConstraintReport episodeReturnConstraint(const Rollout& rollout, double threshold, bool discounted) {
  ConstraintReport report = emptyReport(rollout, threshold);
  if (!rollout.episodes.empty()) {
    double g = meanEpisodeReturn(rollout);
    if (discounted) {
      g = 0.0;
      for (const FinishedEpisode& e : rollout.episodes) g += e.discounted_return;
      g /= static_cast<double>(rollout.episodes.size());
    }
    report.constraint = g - report.threshold;
  }
  const auto by_id = returnById(rollout, discounted);
  for (int t = 0; t < rollout.size(); ++t) {
    const auto it = by_id.find(rollout.buffer.episode_ids[t]);
    if (it != by_id.end()) report.pair_constraint[t] = it->second - report.threshold;
  }
  return report;
}

ConstraintReport criticQConstraint(const Rollout& rollout, double threshold) {
  ConstraintReport report = emptyReport(rollout, threshold);
  double q_sum = 0.0;
  for (int t = 0; t < rollout.size(); ++t) {
    report.pair_constraint[t] = rollout.buffer.returns[t] - report.threshold;
    q_sum += rollout.buffer.returns[t];
  }
  report.constraint = q_sum / rollout.size() - report.threshold;
  return report;
}

ConstraintReport deterministicReturnConstraint(const Rollout& rollout, double threshold) {
  ConstraintReport report = emptyReport(rollout, threshold);
  report.constraint = rollout.estimate_return - report.threshold;
  return report;
}

ConstraintReport correctionQConstraint(const Rollout& rollout, double alpha) {
  ConstraintReport report = emptyReport(rollout, 0.0);
  const int steps = rollout.size();
  double c_sum = 0.0, q_old_sum = 0.0;
  for (int t = 0; t < steps; ++t) {
    report.pair_constraint[t] = rollout.buffer.returns[t] - alpha * rollout.q_old[t];
    c_sum += report.pair_constraint[t];
    q_old_sum += rollout.q_old[t];
  }
  report.constraint = c_sum / steps;
  report.threshold = alpha * q_old_sum / steps;
  return report;
}

ConstraintReport correctionStartValueConstraint(const Rollout& rollout, double alpha, double threshold) {
  ConstraintReport report = emptyReport(rollout, threshold);
  auto by_id = returnById(rollout, true);
  std::unordered_map<long long, double> old_value;
  for (const FinishedEpisode& e : rollout.episodes) old_value[e.id] = e.old_start_value;
  // Summed in the map's order: the recorded reference runs depend on it.
  double c_sum = 0.0, v_sum = 0.0;
  for (const auto& [id, v0] : old_value) {
    c_sum += by_id[id] - alpha * v0;
    v_sum += v0;
  }
  if (!old_value.empty()) {
    report.constraint = c_sum / static_cast<double>(old_value.size());
    report.threshold = alpha * v_sum / static_cast<double>(old_value.size());
  }
  for (int t = 0; t < rollout.size(); ++t) {
    const auto it = old_value.find(rollout.buffer.episode_ids[t]);
    if (it != old_value.end()) report.pair_constraint[t] = by_id[it->first] - alpha * it->second;
  }
  return report;
}

ConstraintReport episodeAlphaConstraint(const Rollout& rollout, const RcbcConfig& config, double threshold,
                                        bool discounted) {
  ConstraintReport report = emptyReport(rollout, threshold);
  double c_sum = 0.0, threshold_sum = 0.0;
  for (const FinishedEpisode& e : rollout.episodes) {
    const double r_hat = rewardThreshold(config, e.alpha);  // the episode's own threshold
    const double g = discounted ? e.discounted_return : e.env_return;
    report.episode_constraint.push_back(g - r_hat);
    report.episode_alpha.push_back(e.alpha);
    c_sum += g - r_hat;
    threshold_sum += r_hat;
  }
  const auto by_id = returnById(rollout, discounted);
  for (int t = 0; t < rollout.size(); ++t) {
    const auto it = by_id.find(rollout.buffer.episode_ids[t]);
    if (it != by_id.end())
      report.pair_constraint[t] = it->second - rewardThreshold(config, rollout.pair_alpha[t]);
  }
  if (!rollout.episodes.empty()) {
    report.constraint = c_sum / rollout.episodes.size();
    report.threshold = threshold_sum / rollout.episodes.size();
  }
  return report;
}

ConstraintReport deterministicAlphaConstraint(const Rollout& rollout, const RcbcConfig& config,
                                              double threshold) {
  ConstraintReport report = emptyReport(rollout, threshold);
  const std::vector<double>& returns = rollout.estimate_alpha_returns;
  if (returns.empty()) return report;
  double c_sum = 0.0, threshold_sum = 0.0;
  for (std::size_t k = 0; k < returns.size(); ++k) {
    const double r_hat = rewardThreshold(config, config.alpha_samples[k]);
    report.episode_constraint.push_back(returns[k] - r_hat);
    report.episode_alpha.push_back(config.alpha_samples[k]);
    c_sum += returns[k] - r_hat;
    threshold_sum += r_hat;
  }
  report.constraint = c_sum / static_cast<double>(returns.size());
  report.threshold = threshold_sum / static_cast<double>(returns.size());
  return report;
}

ConstraintEstimator makeConstraintEstimator(const RcbcConfig& config, bool correcting) {
  const bool discounted = config.estimate == ConstraintEstimate::DiscountedEpisodeReturn;
  if (!config.alpha_samples.empty() && config.estimate == ConstraintEstimate::DeterministicReturn) {
    return [config](const Rollout& r, double alpha) {
      return deterministicAlphaConstraint(r, config, rewardThreshold(config, alpha));
    };
  }
  if (!config.alpha_samples.empty()) {
    return [config, discounted](const Rollout& r, double alpha) {
      return episodeAlphaConstraint(r, config, rewardThreshold(config, alpha), discounted);
    };
  }
  if (correcting && discounted) {
    return [config](const Rollout& r, double alpha) {
      return correctionStartValueConstraint(r, alpha, rewardThreshold(config, alpha));
    };
  }
  if (correcting) return correctionQConstraint;
  if (config.estimate == ConstraintEstimate::DeterministicReturn) {
    return [config](const Rollout& r, double alpha) {
      return deterministicReturnConstraint(r, rewardThreshold(config, alpha));
    };
  }
  return makeReportingEstimator(config);
}

ConstraintEstimator makeReportingEstimator(const RcbcConfig& config) {
  if (config.estimate == ConstraintEstimate::CriticQ) {
    return [config](const Rollout& r, double alpha) {
      return criticQConstraint(r, rewardThreshold(config, alpha));
    };
  }
  const bool discounted = config.estimate == ConstraintEstimate::DiscountedEpisodeReturn;
  return [config, discounted](const Rollout& r, double alpha) {
    return episodeReturnConstraint(r, rewardThreshold(config, alpha), discounted);
  };
}

}  // namespace rcbc::rl
