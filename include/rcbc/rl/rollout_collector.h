#pragma once
// Collects one iteration's env steps from one or more envs, one thread per env, and from
// rollout workers elsewhere (RemoteSlices).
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

// One env with its random streams and its episode in progress, collecting one slice per
// iteration: what RolloutCollector runs one thread of, and rollout_worker_node one process of.
// Slot 0 has the run's own streams (a single-env run), slot i > 0 streams derived from the seed
// and i; episode ids are episodes started * num_slots + slot, unique over the slots.
class SliceCollector {
 public:
  SliceCollector(envs::Env& env, std::uint64_t seed, int slot, int num_slots, double gamma,
                 int max_episode_steps);
  // Fills slice (reset() for its bounds) with `policy`, whose normaliser takes every observation;
  // record_observations also keeps them in slice.observations (a copy of the trainer's policy).
  // `old`: the frozen policy of model correction (hooks.old_policy), or null.
  void collect(Policy& policy, double alpha, const CollectionHooks& hooks, const Policy* old,
               bool record_observations, RolloutSlice& slice);
  // The next collection starts a new episode.
  void abandonEpisode() { need_reset_ = true; }
  envs::Env& env() const { return *env_; }
  int slot() const { return slot_; }
  // The random streams and the episode counter ("<prefix>env_rng", ...).
  void save(nn::Checkpoint& checkpoint, const std::string& prefix) const;
  void load(const nn::Checkpoint& checkpoint, const std::string& prefix);

 private:
  void startEpisode(const Policy* old, const CollectionHooks& hooks);
  void collectStep(RolloutSlice& slice, int t, Policy& policy, double input_alpha, const Policy* old,
                   const CollectionHooks& hooks);
  envs::Env* env_;
  int slot_, num_slots_;
  double gamma_;
  int max_episode_steps_;
  Rng env_rng_, policy_rng_, alpha_rng_;
  envs::Step step_;
  bool need_reset_ = true;
  long long episodes_started_ = 0;
  FinishedEpisode episode_;  // the running one
  double discount_ = 1.0;    // gamma^t of the next reward
  Eigen::MatrixXf step_input_, old_input_;
  Eigen::VectorXf raw_action_;
  Eigen::VectorXd env_action_;
};

// Slots whose envs run in other processes or on other hosts (rcbc_ros::RemoteRolloutWorkers,
// over ROS). Remote slot k is slot (local envs + k) of the iteration's slices.
class RemoteSlices {
 public:
  virtual ~RemoteSlices() = default;
  virtual int count() const = 0;
  // Start of an iteration: sends `policy` as it is before any step of it and asks remote slot k
  // for the steps bounds[k] = [begin, end).
  virtual void request(const Policy& policy, double alpha, const std::vector<std::pair<int, int>>& bounds,
                       bool record_observation_states) = 0;
  // Waits for the asked slices (the implementation decides how long); fills slices[k] and sets
  // arrived[k] for each that came. The collector's own envs collect the others.
  virtual void await(std::vector<RolloutSlice>& slices, std::vector<bool>& arrived) = 0;
};

class RolloutCollector {
 public:
  // envs: same name and spaces, distinct objects, each outliving the collector
  // (std::invalid_argument otherwise). max_episode_steps > 0 truncates longer episodes.
  // remote (optional, outliving the collector): slots after the local envs, collected elsewhere
  // with the streams the threaded collector would give them, so with the same slot count a run
  // is bit-identical to one with as many local envs. Remote slots do not support the hooks'
  // reward_bonus, draw_alpha and old_policy (checkHooks()).
  RolloutCollector(const std::vector<envs::Env*>& envs, std::uint64_t seed, double gamma,
                   int max_episode_steps, RemoteSlices* remote = nullptr);
  ~RolloutCollector();
  RolloutCollector(const RolloutCollector&) = delete;
  RolloutCollector& operator=(const RolloutCollector&) = delete;

  // steps_per_iteration steps with `policy` (updating its normaliser); `alpha` is the policy
  // input's alpha unless hooks.draw_alpha draws one per episode.
  Rollout& collect(Policy& policy, double alpha, int steps_per_iteration, const CollectionHooks& hooks);

  // std::invalid_argument when remote slots are asked for hooks they do not support.
  void checkHooks(const CollectionHooks& hooks) const;
  // The next collection starts a new episode on `env` (nullptr: on every local env).
  void abandonEpisodes(const envs::Env* env = nullptr);
  // Slots: local envs plus remote ones.
  int numEnvs() const;
  int numLocalEnvs() const { return static_cast<int>(slots_.size()); }
  // Remote slices this collector collected with its own envs because they did not arrive.
  long long slicesCollectedLocally() const { return slices_collected_locally_; }
  envs::Env& env(int i);
  const ObservationStates& observationStates() const { return observation_states_; }

  // The local envs' random streams and episode counters (sections "<prefix><env>/..."); remote
  // workers keep their own. An episode in progress cannot be saved: after load() every env
  // starts a new one.
  void save(nn::Checkpoint& checkpoint, const std::string& prefix) const;
  void load(const nn::Checkpoint& checkpoint, const std::string& prefix);

 private:
  void runLocal(const std::vector<std::function<void()>>& jobs);
  void mergeSlice(RolloutSlice& slice, int slot, Policy& policy);
  std::vector<std::unique_ptr<SliceCollector>> slots_;
  std::vector<std::unique_ptr<Policy>> policy_copies_;  // local envs >= 1
  std::vector<std::unique_ptr<Policy>> old_copies_;     // local envs >= 1 (model correction)
  std::vector<RolloutSlice> slices_;                    // one per slot, local then remote
  RemoteSlices* remote_ = nullptr;
  long long slices_collected_locally_ = 0;
  Rollout rollout_;
  ObservationStates observation_states_;
};

// Saves and restores an engine's full state as checkpoint metadata (text, as the standard defines it).
void saveRng(nn::Checkpoint& checkpoint, const std::string& key, const Rng& rng);
void loadRng(const nn::Checkpoint& checkpoint, const std::string& key, Rng& rng);

}  // namespace rcbc::rl
