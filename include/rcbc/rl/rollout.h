#pragma once
// What one iteration's collection produced: the buffer, the episodes that finished in it and
// the metric sums. RolloutCollector fills it; the algorithms, their constraint estimators and
// multipliers and the PPO update read it.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "rcbc/rl/rollout_buffer.h"

namespace rcbc::rl {

struct FinishedEpisode {
  long long id = 0;                // unique in the run: episodes started * envs + env index
  double env_return = 0.0;         // undiscounted env reward
  double discounted_return = 0.0;  // sum_t gamma^t r_t from the reset
  int length = 0;
  double alpha = 0.0;            // alpha-conditioned training: the episode's alpha (else 0)
  double old_start_value = 0.0;  // model correction, episode form: V_old(s0)
};

// Observation bytes -> discrete state of every visited observation (tabular multipliers).
using ObservationStates = std::unordered_map<std::string, int>;
inline std::string observationKey(const Eigen::VectorXd& observation) {
  return std::string(reinterpret_cast<const char*>(observation.data()), observation.size() * sizeof(double));
}

struct Rollout {
  RolloutBuffer buffer;
  std::vector<double> pair_alpha;           // each stored step's episode alpha (0 unless alpha-conditioned)
  Eigen::RowVectorXf q_old;                 // model correction: r + gamma V_old(s') of each step
  std::vector<FinishedEpisode> episodes;    // env 0's first, then env 1's, ... in finishing order
  std::vector<std::pair<int, int>> slices;  // [begin, end) of each env in the buffer
  std::vector<double> metric_sums;          // env metrics summed over the steps
  int divergences = 0;
  // Deterministic-return estimate run after the collection (RCBC); NaN when none ran.
  long long estimate_steps = 0;
  double estimate_return = std::numeric_limits<double>::quiet_NaN();
  // Alpha-conditioned: the estimate at each alpha_samples entry, in list order (empty when none ran).
  std::vector<double> estimate_alpha_returns;
  const ObservationStates* observation_states = nullptr;  // every observation visited so far
  int size() const { return buffer.size; }
};

// One slot's part of an iteration: steps [begin, end) of the rollout buffer and what finished
// in them. Each env of a RolloutCollector fills one, and so does a rollout worker in another
// process, which sends it; the collector copies them into the Rollout in slot order.
struct RolloutSlice {
  int begin = 0, end = 0;
  RolloutBuffer steps;  // end - begin steps at columns 0.. (cut, advantages, returns unused)
  std::vector<double> pair_alpha;
  Eigen::RowVectorXf q_old;               // model correction only
  std::vector<FinishedEpisode> finished;  // in finishing order
  std::vector<double> metric_sums;
  int divergences = 0;
  // The observations the collecting policy's normaliser took, in order, for the trainer's
  // normaliser (none when the trainer's own policy collected: it took them itself).
  Eigen::MatrixXd observations;  // observation size x observed
  int observed = 0;
  std::vector<std::pair<std::string, int>> observation_states;  // tabular multipliers
  int size() const { return end - begin; }
  // Sized for [begin, end) of a policy with these sizes; emptied of the last iteration's results.
  void reset(int slice_begin, int slice_end, int input_size, int action_size, int observation_size,
             std::size_t metrics, bool with_q_old);
};

// The mean undiscounted return and length of the finished episodes (NaN if none).
double meanEpisodeReturn(const Rollout& rollout);
double meanEpisodeLength(const Rollout& rollout);

}  // namespace rcbc::rl
