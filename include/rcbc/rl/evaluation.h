#pragma once
// Deterministic evaluation of a policy: the mode action, seeded env resets.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rcbc/envs/env.h"
#include "rcbc/rl/actor_critic.h"

namespace rcbc::rl {

struct EvaluationResult {
  std::vector<double> returns;  // env reward, undiscounted
  std::vector<int> lengths;
  std::vector<std::string> metric_names;
  std::vector<std::vector<double>> metric_means;                // [episode][metric], mean over steps
  std::vector<std::vector<std::vector<double>>> metric_traces;  // [episode][metric][step], if asked for
  std::vector<std::vector<int>> paths;  // [episode] discrete_state after reset, then after each step
  int divergences = 0;
  double meanReturn() const;
  double meanLength() const;  // NaN when no episode ran
};

// Runs `episodes` episodes with the deterministic (mode) action; env resets are seeded by seed.
// max_steps > 0 truncates longer episodes. record_traces: also each step's metrics (metric_traces),
// for the checkpoint rule's lap smoothness; the estimates and tools need only the means.
EvaluationResult evaluatePolicy(const Policy& policy, envs::Env& env, int episodes, std::uint64_t seed,
                                int max_steps = 0, bool record_traces = false);

// `evaluate` once with the policy input's alpha at each of `alphas`, in order; the policy's alpha
// is restored afterwards.
std::vector<EvaluationResult> evaluateAtAlphas(Policy& policy, const std::vector<double>& alphas,
                                               const std::function<EvaluationResult()>& evaluate);

}  // namespace rcbc::rl
