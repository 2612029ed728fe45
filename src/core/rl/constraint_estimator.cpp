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

ConstraintReport episodeAlphaConstraint(const Rollout& rollout, double r_max, double threshold,
                                        bool discounted) {
  ConstraintReport report = emptyReport(rollout, threshold);
  double c_sum = 0.0, threshold_sum = 0.0;
  for (const FinishedEpisode& e : rollout.episodes) {
    const double r_hat = e.alpha * r_max;  // the episode's own threshold
    const double g = discounted ? e.discounted_return : e.env_return;
    report.episode_constraint.push_back(g - r_hat);
    c_sum += g - r_hat;
    threshold_sum += r_hat;
  }
  const auto by_id = returnById(rollout, discounted);
  for (int t = 0; t < rollout.size(); ++t) {
    const auto it = by_id.find(rollout.buffer.episode_ids[t]);
    if (it != by_id.end()) report.pair_constraint[t] = it->second - rollout.pair_alpha[t] * r_max;
  }
  if (!rollout.episodes.empty()) {
    report.constraint = c_sum / rollout.episodes.size();
    report.threshold = threshold_sum / rollout.episodes.size();
  }
  return report;
}

ConstraintEstimator makeConstraintEstimator(const RcbcConfig& config, bool correcting) {
  const double r_max = config.r_max;
  const bool discounted = config.estimate == ConstraintEstimate::DiscountedEpisodeReturn;
  if (!config.alpha_samples.empty()) {
    return [r_max, discounted](const Rollout& r, double alpha) {
      return episodeAlphaConstraint(r, r_max, alpha * r_max, discounted);
    };
  }
  if (correcting && discounted) {
    return [r_max](const Rollout& r, double alpha) {
      return correctionStartValueConstraint(r, alpha, alpha * r_max);
    };
  }
  if (correcting) return correctionQConstraint;
  if (config.estimate == ConstraintEstimate::DeterministicReturn) {
    return
        [r_max](const Rollout& r, double alpha) { return deterministicReturnConstraint(r, alpha * r_max); };
  }
  return makeReportingEstimator(config);
}

ConstraintEstimator makeReportingEstimator(const RcbcConfig& config) {
  const double r_max = config.r_max;
  if (config.estimate == ConstraintEstimate::CriticQ) {
    return [r_max](const Rollout& r, double alpha) { return criticQConstraint(r, alpha * r_max); };
  }
  const bool discounted = config.estimate == ConstraintEstimate::DiscountedEpisodeReturn;
  return [r_max, discounted](const Rollout& r, double alpha) {
    return episodeReturnConstraint(r, alpha * r_max, discounted);
  };
}

}  // namespace rcbc::rl
