#include "rcbc/rl/rollout_collector.h"

#include <algorithm>
#include <exception>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "rcbc/nn/checkpoint.h"

namespace rcbc::rl {

double meanEpisodeReturn(const Rollout& rollout) {
  if (rollout.episodes.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (const FinishedEpisode& e : rollout.episodes) sum += e.env_return;
  return sum / rollout.episodes.size();
}

double meanEpisodeLength(const Rollout& rollout) {
  if (rollout.episodes.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (const FinishedEpisode& e : rollout.episodes) sum += e.length;
  return sum / rollout.episodes.size();
}

void saveRng(nn::Checkpoint& checkpoint, const std::string& key, const Rng& rng) {
  std::ostringstream out;
  out << rng;
  checkpoint.setMeta(key, out.str());
}

void loadRng(const nn::Checkpoint& checkpoint, const std::string& key, Rng& rng) {
  std::istringstream in(checkpoint.meta(key));
  Rng restored;
  in >> restored;
  if (in.fail()) {
    throw std::runtime_error("checkpoint '" + checkpoint.path() + "': '" + key +
                             "' is not a random engine state; the file is damaged, use another checkpoint");
  }
  rng = restored;
}

void RolloutSlice::reset(int slice_begin, int slice_end, int input_size, int action_size,
                         int observation_size, std::size_t metrics, bool with_q_old) {
  begin = slice_begin;
  end = slice_end;
  const int n = end - begin;
  if (steps.capacity() != n || steps.inputs.rows() != input_size || steps.actions.rows() != action_size)
    steps.reset(input_size, action_size, n);
  steps.size = n;
  pair_alpha.assign(n, 0.0);
  q_old.resize(with_q_old ? n : 0);
  finished.clear();
  metric_sums.assign(metrics, 0.0);
  divergences = 0;
  if (observations.rows() != observation_size || observations.cols() != n)
    observations.resize(observation_size, n);
  observed = 0;
  observation_states.clear();
}

SliceCollector::SliceCollector(envs::Env& env, std::uint64_t seed, int slot, int num_slots, double gamma,
                               int max_episode_steps)
    : env_(&env), slot_(slot), num_slots_(num_slots), gamma_(gamma), max_episode_steps_(max_episode_steps) {
  if (slot < 0 || slot >= num_slots)
    throw std::invalid_argument("SliceCollector: slot " + std::to_string(slot) + " outside 0.." +
                                std::to_string(num_slots - 1));
  // Slot 0: the single-env streams; others: streams derived from those and the slot.
  const auto stream = [&](std::uint64_t s) {
    return slot == 0 ? deriveSeed(seed, s)
                     : deriveSeed(deriveSeed(seed, s), static_cast<std::uint64_t>(slot));
  };
  env_rng_.seed(stream(1));
  policy_rng_.seed(stream(2));
  alpha_rng_.seed(stream(7));
}

void SliceCollector::startEpisode(const Policy* old, const CollectionHooks& hooks) {
  env_->reset(env_rng_, step_);
  need_reset_ = false;
  episode_.env_return = 0.0;
  episode_.discounted_return = 0.0;
  episode_.length = 0;
  discount_ = 1.0;
  episode_.id = ++episodes_started_ * num_slots_ + slot_;
  if (hooks.old_value_at_start) {
    old->makeInputs(step_.observation, old_input_);
    episode_.old_start_value = old->value(old_input_);
  }
  if (hooks.draw_alpha) episode_.alpha = hooks.draw_alpha(alpha_rng_);
}

void SliceCollector::collect(Policy& policy, double alpha, const CollectionHooks& hooks, const Policy* old,
                             bool record_observations, RolloutSlice& slice) {
  // A frozen normaliser (a corrected blend) neither updates nor records: mergeSlice() then adds nothing.
  const bool normalize = policy.config().normalize_observations && !policy.frozenNormalizer();
  raw_action_.resize(policy.actionSize());
  for (int t = 0; t < slice.size(); ++t) {
    if (need_reset_) startEpisode(old, hooks);
    if (normalize) {
      policy.normalizer().update(step_.observation);
      if (record_observations) slice.observations.col(slice.observed++) = step_.observation;
    }
    if (hooks.record_observation_states && step_.discrete_state >= 0)
      slice.observation_states.emplace_back(observationKey(step_.observation), step_.discrete_state);
    const double input_alpha = hooks.draw_alpha ? episode_.alpha : alpha;
    collectStep(slice, t, policy, input_alpha, old, hooks);
  }
  // Bootstrap values of the slice's non-final steps.
  RolloutBuffer& buffer = slice.steps;
  for (int t = 0; t < slice.size(); ++t) {
    if (buffer.episodeEnds(t)) continue;
    if (t + 1 < slice.size()) {
      buffer.next_values[t] = buffer.values[t + 1];
    } else {
      const double input_alpha = hooks.draw_alpha ? episode_.alpha : alpha;
      policy.makeInputs(step_.observation, input_alpha, step_input_);
      buffer.next_values[t] = static_cast<float>(policy.value(step_input_));
    }
  }
}

// Acts in the env and stores step t of the slice: the policy's sample, the rewards, the episode's end.
void SliceCollector::collectStep(RolloutSlice& slice, int t, Policy& policy, double input_alpha,
                                 const Policy* old, const CollectionHooks& hooks) {
  RolloutBuffer& buffer = slice.steps;
  FinishedEpisode& episode = episode_;
  policy.makeInputs(step_.observation, input_alpha, step_input_);
  double log_prob = 0.0, value = 0.0;
  policy.act(step_input_, policy_rng_, false, env_action_, raw_action_, log_prob, value);
  buffer.inputs.col(t) = step_input_.col(0);
  buffer.actions.col(t) = raw_action_;
  buffer.log_probs[t] = static_cast<float>(log_prob);
  buffer.values[t] = static_cast<float>(value);
  buffer.discrete_states[t] = step_.discrete_state;
  buffer.episode_ids[t] = episode.id;
  slice.pair_alpha[t] = episode.alpha;

  env_->step(env_action_, step_);
  ++episode.length;
  const double reward = step_.reward;
  double learning_reward = reward;
  if (hooks.reward_bonus) learning_reward += hooks.reward_bonus(step_);
  buffer.rewards[t] = static_cast<float>(learning_reward);
  buffer.env_rewards[t] = static_cast<float>(reward);
  episode.env_return += reward;
  episode.discounted_return += discount_ * reward;
  discount_ *= gamma_;
  for (std::size_t k = 0; k < slice.metric_sums.size() && k < step_.metrics.size(); ++k) {
    slice.metric_sums[k] += step_.metrics[k];
  }
  if (step_.diverged) ++slice.divergences;
  const bool terminated = step_.terminated || step_.diverged;
  const bool truncated =
      !terminated && (step_.truncated || (max_episode_steps_ > 0 && episode.length >= max_episode_steps_));
  buffer.terminated[t] = terminated;
  buffer.truncated[t] = truncated;
  buffer.next_values[t] = 0.0f;
  if (truncated) {
    policy.makeInputs(step_.observation, input_alpha, step_input_);
    buffer.next_values[t] = static_cast<float>(policy.value(step_input_));
  }
  if (old != nullptr) {
    // Q_old(s,a) = r + gamma V_old(s'): the old critic with the old (frozen) normaliser.
    double next_value = 0.0;
    if (!terminated) {
      old->makeInputs(step_.observation, old_input_);
      next_value = old->value(old_input_);
    }
    slice.q_old[t] = static_cast<float>(reward + gamma_ * next_value);
  }
  if (terminated || truncated) {
    slice.finished.push_back(episode);
    need_reset_ = true;
  }
}

void SliceCollector::save(nn::Checkpoint& checkpoint, const std::string& prefix) const {
  saveRng(checkpoint, prefix + "env_rng", env_rng_);
  saveRng(checkpoint, prefix + "policy_rng", policy_rng_);
  saveRng(checkpoint, prefix + "alpha_rng", alpha_rng_);
  checkpoint.setMeta(prefix + "episodes_started", std::to_string(episodes_started_));
}

void SliceCollector::load(const nn::Checkpoint& checkpoint, const std::string& prefix) {
  need_reset_ = true;
  if (!checkpoint.hasMeta(prefix + "env_rng")) return;  // written before the streams were saved
  loadRng(checkpoint, prefix + "env_rng", env_rng_);
  loadRng(checkpoint, prefix + "policy_rng", policy_rng_);
  loadRng(checkpoint, prefix + "alpha_rng", alpha_rng_);
  episodes_started_ = static_cast<long long>(checkpoint.metaDouble(prefix + "episodes_started"));
}

RolloutCollector::RolloutCollector(const std::vector<envs::Env*>& envs, std::uint64_t seed, double gamma,
                                   int max_episode_steps, RemoteSlices* remote)
    : remote_(remote) {
  if (envs.empty() || envs.front() == nullptr) throw std::invalid_argument("Trainer: needs at least one env");
  const envs::Env& first = *envs.front();
  const int num_slots = static_cast<int>(envs.size()) + (remote != nullptr ? remote->count() : 0);
  for (std::size_t i = 0; i < envs.size(); ++i) {
    const std::string which = "Trainer: env " + std::to_string(i);
    if (envs[i] == nullptr) throw std::invalid_argument(which + " is null");
    for (std::size_t j = 0; j < i; ++j) {
      if (envs[j] == envs[i]) throw std::invalid_argument(which + " is passed twice");
    }
    if (!envs[i]->observationSpace().sameAs(first.observationSpace()) ||
        !envs[i]->actionSpace().sameAs(first.actionSpace()) || envs[i]->name() != first.name()) {
      throw std::invalid_argument(which + " (" + envs[i]->name() + ") differs from env 0 (" + first.name() +
                                  ") in name or spaces");
    }
    slots_.push_back(std::make_unique<SliceCollector>(*envs[i], seed, static_cast<int>(i), num_slots, gamma,
                                                      max_episode_steps));
  }
  policy_copies_.resize(envs.size());
  old_copies_.resize(envs.size());
  slices_.resize(num_slots);
  rollout_.observation_states = &observation_states_;
}

RolloutCollector::~RolloutCollector() = default;

int RolloutCollector::numEnvs() const { return static_cast<int>(slices_.size()); }
envs::Env& RolloutCollector::env(int i) { return slots_.at(i)->env(); }

void RolloutCollector::abandonEpisodes(const envs::Env* env) {
  for (auto& slot : slots_) {
    if (env == nullptr || &slot->env() == env) slot->abandonEpisode();
  }
}

void RolloutCollector::checkHooks(const CollectionHooks& hooks) const {
  if (numLocalEnvs() < numEnvs() && (hooks.reward_bonus || hooks.draw_alpha || hooks.old_policy != nullptr))
    throw std::invalid_argument(
        "remote rollout workers collect without a reward bonus (ppo_rs), per-episode alpha draws "
        "(rcbc.alpha_samples) or model correction (rcbc.correction_checkpoint): use local workers for those");
}

// Runs jobs[i] for local env i, env 0's in this thread; rethrows the first failure.
void RolloutCollector::runLocal(const std::vector<std::function<void()>>& jobs) {
  std::vector<std::exception_ptr> errors(jobs.size());
  const auto run = [&](std::size_t i) {
    try {
      jobs[i]();
    } catch (...) {
      errors[i] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(jobs.size());
  for (std::size_t i = 1; i < jobs.size(); ++i) threads.emplace_back(run, i);
  run(0);
  for (auto& thread : threads) thread.join();
  for (const auto& error : errors) {
    if (error) std::rethrow_exception(error);
  }
}

Rollout& RolloutCollector::collect(Policy& policy, double alpha, int steps, const CollectionHooks& hooks) {
  const int slots = numEnvs();  // steps >= slots: the trainer checks it
  const int local = numLocalEnvs();
  checkHooks(hooks);
  RolloutBuffer& buffer = rollout_.buffer;
  if (buffer.capacity() != steps || buffer.inputs.rows() != policy.inputSize() ||
      buffer.actions.rows() != policy.actionSize()) {
    buffer.reset(policy.inputSize(), policy.actionSize(), steps);
  }
  rollout_.pair_alpha.assign(steps, 0.0);
  if (hooks.old_policy != nullptr) rollout_.q_old.resize(steps);
  const std::size_t metrics = slots_.front()->env().metricNames().size();
  const auto reset = [&](RolloutSlice& slice, int begin, int end) {
    slice.reset(begin, end, policy.inputSize(), policy.actionSize(), policy.observationSize(), metrics,
                hooks.old_policy != nullptr);
  };
  rollout_.slices.clear();
  std::vector<std::pair<int, int>> remote_bounds;
  for (int i = 0, begin = 0; i < slots; ++i) {
    const int end = begin + steps / slots + (i < steps % slots ? 1 : 0);
    rollout_.slices.emplace_back(begin, end);
    if (i < local) {
      reset(slices_[i], begin, end);
    } else {
      remote_bounds.emplace_back(begin, end);
    }
    begin = end;
  }
  // The remote workers get the policy as it is before any step: env 0 updates its normaliser.
  std::unique_ptr<Policy> start_policy;
  if (local < slots) {
    start_policy = std::make_unique<Policy>(policy);
    remote_->request(policy, alpha, remote_bounds, hooks.record_observation_states);
  }
  for (int i = 1; i < local; ++i) {
    if (policy_copies_[i] == nullptr) {
      policy_copies_[i] = std::make_unique<Policy>(policy);
    } else {
      *policy_copies_[i] = policy;
    }
    if (hooks.old_policy != nullptr && old_copies_[i] == nullptr)
      old_copies_[i] = std::make_unique<Policy>(*hooks.old_policy);
  }
  const auto old = [&](int i) { return i == 0 ? hooks.old_policy : old_copies_[i].get(); };
  std::vector<std::function<void()>> jobs(local);
  for (int i = 0; i < local; ++i) {
    jobs[i] = [&, i] {
      slots_[i]->collect(i == 0 ? policy : *policy_copies_[i], alpha, hooks, old(i), i > 0, slices_[i]);
    };
  }
  runLocal(jobs);

  if (local < slots) {
    std::vector<RolloutSlice> remote(slots - local);
    std::vector<bool> arrived(remote.size(), false);
    remote_->await(remote, arrived);
    // A slice that did not arrive is collected here, round robin over the local envs, each with
    // the policy the worker would have used.
    std::vector<std::vector<int>> missing(local);
    for (std::size_t k = 0; k < remote.size(); ++k) {
      const int slot = local + static_cast<int>(k);
      if (arrived[k]) {
        slices_[slot] = std::move(remote[k]);
      } else {
        reset(slices_[slot], remote_bounds[k].first, remote_bounds[k].second);
        missing[slices_collected_locally_++ % local].push_back(slot);
      }
    }
    for (int i = 0; i < local; ++i) {
      jobs[i] = [&, i] {
        for (int slot : missing[i]) {
          Policy worker_policy = *start_policy;
          slots_[i]->collect(worker_policy, alpha, hooks, old(i), true, slices_[slot]);
        }
      };
    }
    runLocal(jobs);
  }

  buffer.size = steps;
  // Merge in slot order (deterministic for a fixed seed and number of slots).
  rollout_.episodes.clear();
  rollout_.metric_sums.assign(metrics, 0.0);
  rollout_.divergences = 0;
  rollout_.estimate_steps = 0;
  rollout_.estimate_return = std::numeric_limits<double>::quiet_NaN();
  rollout_.estimate_alpha_returns.clear();
  for (int i = 0; i < slots; ++i) mergeSlice(slices_[i], i, policy);
  return rollout_;
}

// Copies slot's slice into the rollout and its normaliser observations into `policy`.
void RolloutCollector::mergeSlice(RolloutSlice& slice, int slot, Policy& policy) {
  RolloutBuffer& buffer = rollout_.buffer;
  const RolloutBuffer& steps = slice.steps;
  const int b = slice.begin, n = slice.size();
  buffer.inputs.middleCols(b, n) = steps.inputs.leftCols(n);
  buffer.actions.middleCols(b, n) = steps.actions.leftCols(n);
  buffer.log_probs.segment(b, n) = steps.log_probs.head(n);
  buffer.values.segment(b, n) = steps.values.head(n);
  buffer.rewards.segment(b, n) = steps.rewards.head(n);
  buffer.env_rewards.segment(b, n) = steps.env_rewards.head(n);
  buffer.next_values.segment(b, n) = steps.next_values.head(n);
  std::copy_n(steps.terminated.begin(), n, buffer.terminated.begin() + b);
  std::copy_n(steps.truncated.begin(), n, buffer.truncated.begin() + b);
  std::copy_n(steps.discrete_states.begin(), n, buffer.discrete_states.begin() + b);
  std::copy_n(steps.episode_ids.begin(), n, buffer.episode_ids.begin() + b);
  std::fill_n(buffer.cut.begin() + b, n, 0);
  buffer.cut[b + n - 1] = slot + 1 < numEnvs() ? 1 : 0;
  std::copy_n(slice.pair_alpha.begin(), n, rollout_.pair_alpha.begin() + b);
  if (slice.q_old.size() == n) rollout_.q_old.segment(b, n) = slice.q_old;
  rollout_.episodes.insert(rollout_.episodes.end(), slice.finished.begin(), slice.finished.end());
  for (std::size_t k = 0; k < rollout_.metric_sums.size() && k < slice.metric_sums.size(); ++k)
    rollout_.metric_sums[k] += slice.metric_sums[k];
  rollout_.divergences += slice.divergences;
  for (int j = 0; j < slice.observed; ++j) policy.normalizer().update(slice.observations.col(j));
  for (auto& [key, state] : slice.observation_states) observation_states_.emplace(std::move(key), state);
}

void RolloutCollector::save(nn::Checkpoint& checkpoint, const std::string& prefix) const {
  for (const auto& slot : slots_) slot->save(checkpoint, prefix + std::to_string(slot->slot()) + "/");
}

void RolloutCollector::load(const nn::Checkpoint& checkpoint, const std::string& prefix) {
  for (auto& slot : slots_) slot->load(checkpoint, prefix + std::to_string(slot->slot()) + "/");
}

}  // namespace rcbc::rl
