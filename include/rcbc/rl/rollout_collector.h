#pragma once
// Collects one iteration's env steps from one or more envs, one thread per env.
// Each iteration's steps are split into contiguous slices (the first T % N envs collect one
// more). Env 0 acts with the caller's policy and the run's own random streams, exactly as a
// single-env collector; env i > 0 has streams derived from the seed and i and acts with a copy
// of the policy taken at the start of the iteration, whose normaliser observations are merged
// into the caller's afterwards, in env order. Deterministic for a fixed seed and env count.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rcbc/common/random.h"
#include "rcbc/envs/env.h"
#include "rcbc/rl/actor_critic.h"
#include "rcbc/rl/rollout.h"

namespace rcbc::nn {
class Checkpoint;
}

namespace rcbc::rl {

// What an algorithm asks of the collection (SB3 would use env wrappers and callbacks).
struct CollectionHooks {
  // Added to the learning reward of each step (PPO+RS); returns and metrics keep the env reward.
  std::function<double(const envs::Step&)> reward_bonus;
  // Alpha-conditioned training: each episode's alpha, drawn at its reset; the policy input carries it.
  std::function<double(Rng&)> draw_alpha;
  // Model correction: the frozen old policy; Q_old(s,a) = r + gamma V_old(s') of every step.
  const Policy* old_policy = nullptr;
  // ... and V_old(s0) of every episode (Eq. 7 at the episode's first pair).
  bool old_value_at_start = false;
  // Tabular multipliers: remember the discrete state of every visited observation.
  bool record_observation_states = false;
};

class RolloutCollector {
 public:
  // envs: same name and spaces, distinct objects, each outliving the collector
  // (std::invalid_argument otherwise). max_episode_steps > 0 truncates longer episodes.
  RolloutCollector(const std::vector<envs::Env*>& envs, std::uint64_t seed, double gamma,
                   int max_episode_steps);
  ~RolloutCollector();
  RolloutCollector(const RolloutCollector&) = delete;
  RolloutCollector& operator=(const RolloutCollector&) = delete;

  // steps_per_iteration steps with `policy` (updating its normaliser); `alpha` is the policy
  // input's alpha unless hooks.draw_alpha draws one per episode.
  Rollout& collect(Policy& policy, double alpha, int steps_per_iteration, const CollectionHooks& hooks);

  // The next collection starts a new episode on `env` (nullptr: on every env).
  void abandonEpisodes(const envs::Env* env = nullptr);
  int numEnvs() const;
  envs::Env& env(int i);
  const ObservationStates& observationStates() const { return observation_states_; }

  // The random streams and episode counters (sections "<prefix><env>/..."). An episode in
  // progress cannot be saved: after load() every env starts a new one.
  void save(nn::Checkpoint& checkpoint, const std::string& prefix) const;
  void load(const nn::Checkpoint& checkpoint, const std::string& prefix);

 private:
  struct EnvSlot;
  void collectSlice(EnvSlot& slot, Policy& policy, double alpha, const CollectionHooks& hooks);
  void startEpisode(EnvSlot& slot, const Policy* old, const CollectionHooks& hooks);
  void collectStep(EnvSlot& slot, int t, Policy& policy, double input_alpha, const Policy* old,
                   const CollectionHooks& hooks);
  std::vector<std::unique_ptr<EnvSlot>> slots_;
  double gamma_;
  int max_episode_steps_;
  Rollout rollout_;
  ObservationStates observation_states_;
};

// Saves and restores an engine's full state as checkpoint metadata (text, as the standard defines it).
void saveRng(nn::Checkpoint& checkpoint, const std::string& key, const Rng& rng);
void loadRng(const nn::Checkpoint& checkpoint, const std::string& key, Rng& rng);

}  // namespace rcbc::rl
