#pragma once
// Constraint estimators: C = E_hat[Q] - R_hat from one rollout, globally and per stored pair.
// Each is a pure function of a Rollout (the deterministic-return estimate reads the episodes the
// RCBC algorithm ran into Rollout::estimate_return). Why each exists: docs/design.md.
#include <memory>
#include <vector>

#include "rcbc/rl/rollout.h"

namespace rcbc::rl {

struct RcbcConfig;

struct ConstraintReport {
  double constraint = std::numeric_limits<double>::quiet_NaN();  // unnormalised; NaN: no estimate
  double threshold = 0.0;               // R_hat (the mean when it differs per pair or episode)
  std::vector<double> pair_constraint;  // per stored pair; NaN: no estimate for it
  // Per Rollout::episodes entry (alpha-conditioned: against its own threshold), else empty.
  std::vector<double> episode_constraint;
};

class ConstraintEstimator {
 public:
  virtual ~ConstraintEstimator() = default;
  // alpha: the run's alpha (R_hat = alpha * r_max, or alpha * Q_old when correcting).
  virtual ConstraintReport estimate(const Rollout& rollout, double alpha) const = 0;
};

// Mean return of the finished episodes, undiscounted or discounted from the reset; each pair of
// a finished episode gets G(episode) - R_hat.
class EpisodeReturnEstimator : public ConstraintEstimator {
 public:
  EpisodeReturnEstimator(double r_max, bool discounted) : r_max_(r_max), discounted_(discounted) {}
  ConstraintReport estimate(const Rollout& rollout, double alpha) const override;

 private:
  double r_max_;
  bool discounted_;
};

// Mean over the visited pairs of the critic's lambda-return Q_hat(s,a) = A_GAE + V(s).
class CriticQEstimator : public ConstraintEstimator {
 public:
  explicit CriticQEstimator(double r_max) : r_max_(r_max) {}
  ConstraintReport estimate(const Rollout& rollout, double alpha) const override;

 private:
  double r_max_;
};

// The mean return of the deterministic episodes in Rollout::estimate_return (NaN between estimates).
class DeterministicReturnEstimator : public ConstraintEstimator {
 public:
  explicit DeterministicReturnEstimator(double r_max) : r_max_(r_max) {}
  ConstraintReport estimate(const Rollout& rollout, double alpha) const override;

 private:
  double r_max_;
};

// Model correction (Eq. 7): C(s,a) = Q_hat(s,a) - alpha * Q_old(s,a) per pair.
class CorrectionQEstimator : public ConstraintEstimator {
 public:
  ConstraintReport estimate(const Rollout& rollout, double alpha) const override;
};

// Model correction at the episode's first pair: C = G_gamma(episode) - alpha * V_old(s0).
class CorrectionStartValueEstimator : public ConstraintEstimator {
 public:
  // r_max: the reported threshold (alpha * r_max) of an iteration in which no episode finished.
  explicit CorrectionStartValueEstimator(double r_max) : r_max_(r_max) {}
  ConstraintReport estimate(const Rollout& rollout, double alpha) const override;

 private:
  double r_max_;
};

// Alpha-conditioned training: each episode against its own threshold alpha_e * r_max.
class EpisodeAlphaEstimator : public ConstraintEstimator {
 public:
  EpisodeAlphaEstimator(double r_max, bool discounted) : r_max_(r_max), discounted_(discounted) {}
  ConstraintReport estimate(const Rollout& rollout, double alpha) const override;

 private:
  double r_max_;
  bool discounted_;
};

// RCBC's estimator for its configuration (rcbc.estimate, correction, alpha sampling).
std::unique_ptr<ConstraintEstimator> makeConstraintEstimator(const RcbcConfig& config, bool correcting);
// What the baselines report for comparison: critic_q, or the (discounted) episode return.
std::unique_ptr<ConstraintEstimator> makeReportingEstimator(const RcbcConfig& config);

// What a constraint value is divided by before a multiplier update (rcbc.normalization):
// |r_max|, |threshold| or 1; a scale of ~0 counts as 1.
double constraintScale(const RcbcConfig& config, double threshold);

}  // namespace rcbc::rl
