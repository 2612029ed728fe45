#include "rcbc/rl/rollout_collector.h"

#include <exception>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "rcbc/nn/checkpoint.h"

namespace rcbc::rl {

namespace {}  // namespace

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

// One env, its random streams and its episode in progress; this iteration's slice and what
// finished in it.
struct RolloutCollector::EnvSlot {
  int index = 0;
  envs::Env* env = nullptr;
  Rng env_rng, policy_rng, alpha_rng;
  envs::Step step;
  bool need_reset = true;
  long long episodes_started = 0;
  FinishedEpisode episode;  // the running one
  double discount = 1.0;    // gamma^t of the next reward
  Eigen::MatrixXf step_input, old_input;
  Eigen::VectorXf raw_action;
  Eigen::VectorXd env_action;
  std::unique_ptr<Policy> policy, old_policy;  // envs >= 1: own copies
  // Envs >= 1: the observations their copy's normaliser saw and their discrete states, merged
  // into the caller's normaliser and observation_states_ after the collection.
  Eigen::MatrixXd observations;
  int observed = 0;
  std::vector<std::pair<std::string, int>> observation_states;
  int begin = 0, end = 0;
  std::vector<FinishedEpisode> finished;
  std::vector<double> metric_sums;
  int divergences = 0;
  std::exception_ptr error;
};

RolloutCollector::RolloutCollector(const std::vector<envs::Env*>& envs, std::uint64_t seed, double gamma,
                                   int max_episode_steps)
    : gamma_(gamma), max_episode_steps_(max_episode_steps) {
  if (envs.empty() || envs.front() == nullptr) throw std::invalid_argument("Trainer: needs at least one env");
  const envs::Env& first = *envs.front();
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
    auto slot = std::make_unique<EnvSlot>();
    slot->index = static_cast<int>(i);
    slot->env = envs[i];
    // Env 0: the single-env streams; others: streams derived from those and i.
    auto stream = [&](std::uint64_t s) {
      return i == 0 ? deriveSeed(seed, s) : deriveSeed(deriveSeed(seed, s), i);
    };
    slot->env_rng.seed(stream(1));
    slot->policy_rng.seed(stream(2));
    slot->alpha_rng.seed(stream(7));
    slots_.push_back(std::move(slot));
  }
  rollout_.observation_states = &observation_states_;
}

RolloutCollector::~RolloutCollector() = default;

int RolloutCollector::numEnvs() const { return static_cast<int>(slots_.size()); }
envs::Env& RolloutCollector::env(int i) { return *slots_.at(i)->env; }

void RolloutCollector::abandonEpisodes(const envs::Env* env) {
  for (auto& slot : slots_) {
    if (env == nullptr || slot->env == env) slot->need_reset = true;
  }
}

Rollout& RolloutCollector::collect(Policy& policy, double alpha, int steps, const CollectionHooks& hooks) {
  const int envs = numEnvs();  // steps >= envs: the trainer checks it
  RolloutBuffer& buffer = rollout_.buffer;
  if (buffer.capacity() != steps || buffer.inputs.rows() != policy.inputSize() ||
      buffer.actions.rows() != policy.actionSize()) {
    buffer.reset(policy.inputSize(), policy.actionSize(), steps);
  }
  rollout_.pair_alpha.assign(steps, 0.0);
  if (hooks.old_policy != nullptr) rollout_.q_old.resize(steps);
  const std::size_t metrics = slots_.front()->env->metricNames().size();
  rollout_.slices.clear();
  for (int i = 0, begin = 0; i < envs; ++i) {
    EnvSlot& slot = *slots_[i];
    slot.begin = begin;
    slot.end = begin + steps / envs + (i < steps % envs ? 1 : 0);
    begin = slot.end;
    rollout_.slices.emplace_back(slot.begin, slot.end);
    slot.finished.clear();
    slot.metric_sums.assign(metrics, 0.0);
    slot.divergences = 0;
    slot.error = nullptr;
    slot.raw_action.resize(policy.actionSize());
    buffer.cut[slot.end - 1] = i + 1 < envs ? 1 : 0;
    if (i > 0) {
      if (slot.policy == nullptr) {
        slot.policy = std::make_unique<Policy>(policy);
      } else {
        *slot.policy = policy;
      }
      if (hooks.old_policy != nullptr && slot.old_policy == nullptr)
        slot.old_policy = std::make_unique<Policy>(*hooks.old_policy);
      slot.observations.resize(policy.observationSize(), slot.end - slot.begin);
      slot.observed = 0;
      slot.observation_states.clear();
    }
  }
  auto run = [&](EnvSlot& slot) {
    try {
      collectSlice(slot, slot.index == 0 ? policy : *slot.policy, alpha, hooks);
    } catch (...) {
      slot.error = std::current_exception();
    }
  };
  if (envs == 1) {
    run(*slots_[0]);
  } else {
    std::vector<std::thread> threads;
    threads.reserve(envs - 1);
    for (int i = 1; i < envs; ++i) threads.emplace_back(run, std::ref(*slots_[i]));
    run(*slots_[0]);
    for (auto& thread : threads) thread.join();
  }
  for (const auto& slot : slots_) {
    if (slot->error) std::rethrow_exception(slot->error);
  }
  buffer.size = steps;
  // Merge in env order (deterministic for a fixed seed and number of envs).
  rollout_.episodes.clear();
  rollout_.metric_sums.assign(metrics, 0.0);
  rollout_.divergences = 0;
  rollout_.estimate_steps = 0;
  rollout_.estimate_return = std::numeric_limits<double>::quiet_NaN();
  rollout_.estimate_alpha_returns.clear();
  for (auto& slot : slots_) {
    rollout_.episodes.insert(rollout_.episodes.end(), slot->finished.begin(), slot->finished.end());
    for (std::size_t k = 0; k < metrics; ++k) rollout_.metric_sums[k] += slot->metric_sums[k];
    rollout_.divergences += slot->divergences;
    if (slot->index > 0) {
      for (int j = 0; j < slot->observed; ++j) policy.normalizer().update(slot->observations.col(j));
      for (auto& [key, state] : slot->observation_states) observation_states_.emplace(std::move(key), state);
    }
  }
  return rollout_;
}

void RolloutCollector::startEpisode(EnvSlot& slot, const Policy* old, const CollectionHooks& hooks) {
  FinishedEpisode& episode = slot.episode;
  slot.env->reset(slot.env_rng, slot.step);
  slot.need_reset = false;
  episode.env_return = 0.0;
  episode.discounted_return = 0.0;
  episode.length = 0;
  slot.discount = 1.0;
  episode.id = ++slot.episodes_started * numEnvs() + slot.index;
  if (hooks.old_value_at_start) {
    old->makeInputs(slot.step.observation, slot.old_input);
    episode.old_start_value = old->value(slot.old_input);
  }
  if (hooks.draw_alpha) episode.alpha = hooks.draw_alpha(slot.alpha_rng);
}

void RolloutCollector::collectSlice(EnvSlot& slot, Policy& policy, double alpha,
                                    const CollectionHooks& hooks) {
  const Policy* old = hooks.old_policy == nullptr ? nullptr
                      : slot.index == 0           ? hooks.old_policy
                                                  : slot.old_policy.get();
  const bool normalize = policy.config().normalize_observations;
  for (int t = slot.begin; t < slot.end; ++t) {
    if (slot.need_reset) startEpisode(slot, old, hooks);
    if (normalize) {
      policy.normalizer().update(slot.step.observation);
      if (slot.index > 0) slot.observations.col(slot.observed++) = slot.step.observation;
    }
    if (hooks.record_observation_states && slot.step.discrete_state >= 0) {
      if (slot.index == 0) {
        observation_states_.emplace(observationKey(slot.step.observation), slot.step.discrete_state);
      } else {
        slot.observation_states.emplace_back(observationKey(slot.step.observation), slot.step.discrete_state);
      }
    }
    const double input_alpha = hooks.draw_alpha ? slot.episode.alpha : alpha;
    collectStep(slot, t, policy, input_alpha, old, hooks);
  }
  // Bootstrap values of the slice's non-final steps.
  RolloutBuffer& buffer = rollout_.buffer;
  for (int t = slot.begin; t < slot.end; ++t) {
    if (buffer.episodeEnds(t)) continue;
    if (t + 1 < slot.end) {
      buffer.next_values[t] = buffer.values[t + 1];
    } else {
      const double input_alpha = hooks.draw_alpha ? slot.episode.alpha : alpha;
      policy.makeInputs(slot.step.observation, input_alpha, slot.step_input);
      buffer.next_values[t] = static_cast<float>(policy.value(slot.step_input));
    }
  }
}

// Acts in slot's env and stores step t: the policy's sample, the rewards, the episode's end.
void RolloutCollector::collectStep(EnvSlot& slot, int t, Policy& policy, double input_alpha,
                                   const Policy* old, const CollectionHooks& hooks) {
  RolloutBuffer& buffer = rollout_.buffer;
  FinishedEpisode& episode = slot.episode;
  policy.makeInputs(slot.step.observation, input_alpha, slot.step_input);
  double log_prob = 0.0, value = 0.0;
  policy.act(slot.step_input, slot.policy_rng, false, slot.env_action, slot.raw_action, log_prob, value);
  buffer.inputs.col(t) = slot.step_input.col(0);
  buffer.actions.col(t) = slot.raw_action;
  buffer.log_probs[t] = static_cast<float>(log_prob);
  buffer.values[t] = static_cast<float>(value);
  buffer.discrete_states[t] = slot.step.discrete_state;
  buffer.episode_ids[t] = episode.id;
  rollout_.pair_alpha[t] = episode.alpha;

  slot.env->step(slot.env_action, slot.step);
  ++episode.length;
  const double reward = slot.step.reward;
  double learning_reward = reward;
  if (hooks.reward_bonus) learning_reward += hooks.reward_bonus(slot.step);
  buffer.rewards[t] = static_cast<float>(learning_reward);
  buffer.env_rewards[t] = static_cast<float>(reward);
  episode.env_return += reward;
  episode.discounted_return += slot.discount * reward;
  slot.discount *= gamma_;
  for (std::size_t k = 0; k < slot.metric_sums.size() && k < slot.step.metrics.size(); ++k) {
    slot.metric_sums[k] += slot.step.metrics[k];
  }
  if (slot.step.diverged) ++slot.divergences;
  const bool terminated = slot.step.terminated || slot.step.diverged;
  const bool truncated = !terminated && (slot.step.truncated ||
                                         (max_episode_steps_ > 0 && episode.length >= max_episode_steps_));
  buffer.terminated[t] = terminated;
  buffer.truncated[t] = truncated;
  buffer.next_values[t] = 0.0f;
  if (truncated) {
    policy.makeInputs(slot.step.observation, input_alpha, slot.step_input);
    buffer.next_values[t] = static_cast<float>(policy.value(slot.step_input));
  }
  if (old != nullptr) {
    // Q_old(s,a) = r + gamma V_old(s'): the old critic with the old (frozen) normaliser.
    double next_value = 0.0;
    if (!terminated) {
      old->makeInputs(slot.step.observation, slot.old_input);
      next_value = old->value(slot.old_input);
    }
    rollout_.q_old[t] = static_cast<float>(reward + gamma_ * next_value);
  }
  if (terminated || truncated) {
    slot.finished.push_back(episode);
    slot.need_reset = true;
  }
}

void RolloutCollector::save(nn::Checkpoint& checkpoint, const std::string& prefix) const {
  for (const auto& slot : slots_) {
    const std::string p = prefix + std::to_string(slot->index) + "/";
    saveRng(checkpoint, p + "env_rng", slot->env_rng);
    saveRng(checkpoint, p + "policy_rng", slot->policy_rng);
    saveRng(checkpoint, p + "alpha_rng", slot->alpha_rng);
    checkpoint.setMeta(p + "episodes_started", std::to_string(slot->episodes_started));
  }
}

void RolloutCollector::load(const nn::Checkpoint& checkpoint, const std::string& prefix) {
  for (auto& slot : slots_) {
    const std::string p = prefix + std::to_string(slot->index) + "/";
    slot->need_reset = true;
    if (!checkpoint.hasMeta(p + "env_rng")) continue;  // written before the streams were saved
    loadRng(checkpoint, p + "env_rng", slot->env_rng);
    loadRng(checkpoint, p + "policy_rng", slot->policy_rng);
    loadRng(checkpoint, p + "alpha_rng", slot->alpha_rng);
    slot->episodes_started = static_cast<long long>(checkpoint.metaDouble(p + "episodes_started"));
  }
}

}  // namespace rcbc::rl
