#pragma once
// Constraint estimators: C = E_hat[Q] - R_hat from one rollout, globally and per stored pair.
// Each is a pure function of a Rollout (the deterministic-return estimate reads the episodes the
// RCBC algorithm ran, in Rollout::estimate_return). Why each exists: docs/design.md.
#include <functional>
#include <vector>

#include "rcbc/rl/rollout.h"

namespace rcbc::rl {

struct RcbcConfig;

struct ConstraintReport {
  double constraint = std::numeric_limits<double>::quiet_NaN();  // unnormalised; NaN: no estimate
  double threshold = 0.0;               // R_hat (the mean when it differs per pair or episode)
  std::vector<double> pair_constraint;  // per stored pair; NaN: no estimate for it
  // Alpha-conditioned: one constraint per episode (or per alpha of a deterministic estimate),
  // against its own threshold, with the alpha it ran at; else empty.
  std::vector<double> episode_constraint;
  std::vector<double> episode_alpha;
};

// The estimators: pure functions of a rollout. threshold = rewardThreshold(alpha) where it is fixed.
// Mean return of the finished episodes (undiscounted, or discounted from the reset); each pair of
// a finished episode gets G(episode) - R_hat.
ConstraintReport episodeReturnConstraint(const Rollout& rollout, double threshold, bool discounted);
// Mean over the visited pairs of the critic's lambda-return Q_hat(s,a) = A_GAE + V(s).
ConstraintReport criticQConstraint(const Rollout& rollout, double threshold);
// The mean return of the deterministic episodes in Rollout::estimate_return (NaN between estimates).
ConstraintReport deterministicReturnConstraint(const Rollout& rollout, double threshold);
// Model correction (Eq. 7): C(s,a) = Q_hat(s,a) - alpha * Q_old(s,a) per pair.
ConstraintReport correctionQConstraint(const Rollout& rollout, double alpha);
// Model correction at the episode's first pair: C = G_gamma(episode) - alpha * V_old(s0);
// `threshold` is reported when no episode finished.
ConstraintReport correctionStartValueConstraint(const Rollout& rollout, double alpha, double threshold);
// Alpha-conditioned training: each episode against its own threshold rewardThreshold(config,
// alpha_e) (also per pair); `threshold` is reported when no episode finished.
ConstraintReport episodeAlphaConstraint(const Rollout& rollout, const RcbcConfig& config, double threshold,
                                        bool discounted);
// Alpha-conditioned, deterministic: each alpha_samples entry's deterministic return against its
// own threshold (Rollout::estimate_alpha_returns; no constraint between estimates).
ConstraintReport deterministicAlphaConstraint(const Rollout& rollout, const RcbcConfig& config,
                                              double threshold);

// An estimator bound to its configuration: (rollout, the run's alpha) -> report.
using ConstraintEstimator = std::function<ConstraintReport(const Rollout& rollout, double alpha)>;

// RCBC's estimator for its configuration (rcbc.estimate, correction, alpha sampling).
ConstraintEstimator makeConstraintEstimator(const RcbcConfig& config, bool correcting);
// What the baselines report for comparison: critic_q, or the (discounted) episode return.
ConstraintEstimator makeReportingEstimator(const RcbcConfig& config);

// What a constraint value is divided by before a multiplier update (rcbc.normalization):
// |r_max|, |threshold| or 1; a scale of ~0 counts as 1.
double constraintScale(const RcbcConfig& config, double threshold);

}  // namespace rcbc::rl
