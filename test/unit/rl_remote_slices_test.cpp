// Remote collection slots (RolloutCollector with RemoteSlices): with the slot count fixed, a run
// whose slots 1.. are collected by workers is bit-identical to the threaded run; a slice that
// does not arrive is collected by the local envs and training goes on. The workers here are the
// worker core of rollout_worker_node (SliceCollector on its own env, the policy rebuilt from
// the layout image plus the iteration's parameters and normaliser statistics), without ROS.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <stdexcept>
#include <thread>

#include "rcbc/envs/env_factory.h"
#include "rcbc/rl/trainer.h"

using rcbc::rl::Policy;
using rcbc::rl::RolloutSlice;
using rcbc::rl::Trainer;
using rcbc::rl::TrainerConfig;

namespace {

// Workers for slots first_slot.. of num_slots, each on its own env and thread.
class InProcessWorkers : public rcbc::rl::RemoteSlices {
 public:
  InProcessWorkers(const std::string& env_name, int count, int first_slot, const TrainerConfig& config) {
    for (int k = 0; k < count; ++k) {
      envs_.push_back(rcbc::envs::makeEnv(env_name, {}, RCBC_SOURCE_DIR));
      collectors_.push_back(std::make_unique<rcbc::rl::SliceCollector>(
          *envs_.back(), config.seed, first_slot + k, first_slot + count, config.ppo.gamma,
          config.ppo.max_episode_steps));
    }
    policies_.resize(count);
    slices_.resize(count);
  }
  int count() const override { return static_cast<int>(collectors_.size()); }
  void request(const Policy& policy, double alpha, const std::vector<std::pair<int, int>>& bounds,
               bool record_observation_states) override {
    hooks_.record_observation_states = record_observation_states;
    ++requests;
    for (int k = 0; k < count(); ++k) {
      // What goes over the wire: the layout once, then parameters and normaliser statistics.
      if (policies_[k] == nullptr) {
        rcbc::nn::Checkpoint layout;
        policy.save(layout, "policy/");
        policies_[k] = std::make_unique<Policy>(
            Policy::load(rcbc::nn::Checkpoint::parse(layout.serialize(), "layout"), "policy/"));
      }
      policies_[k]->parameters() = policy.parameters();
      const auto& n = policy.normalizer();
      policies_[k]->normalizer().setState(n.count(), n.mean(), n.m2());
      slices_[k].reset(bounds[k].first, bounds[k].second, policy.inputSize(), policy.actionSize(),
                       policy.observationSize(), envs_[k]->metricNames().size(), false);
      threads_.emplace_back([this, k, alpha] {
        collectors_[k]->collect(*policies_[k], alpha, hooks_, nullptr, true, slices_[k]);
      });
    }
  }
  void await(std::vector<RolloutSlice>& slices, std::vector<bool>& arrived) override {
    for (auto& t : threads_) t.join();
    threads_.clear();
    for (int k = 0; k < count(); ++k) {
      // A "dead" worker: its slice never comes (it collected it, but nobody hears of it).
      if (k == drop_worker && requests == drop_at_request) {
        collectors_[k]->abandonEpisode();
        continue;
      }
      slices[k] = slices_[k];
      arrived[k] = true;
    }
  }
  int drop_worker = -1, drop_at_request = -1, requests = 0;

 private:
  std::vector<std::unique_ptr<rcbc::envs::Env>> envs_;
  std::vector<std::unique_ptr<rcbc::rl::SliceCollector>> collectors_;
  std::vector<std::unique_ptr<Policy>> policies_;
  std::vector<RolloutSlice> slices_;
  std::vector<std::thread> threads_;
  rcbc::rl::CollectionHooks hooks_;
};

TrainerConfig pendulumConfig() {
  TrainerConfig cfg;
  cfg.algorithm = "ppo";
  cfg.seed = 11;
  cfg.ppo.steps_per_iteration = 301;  // uneven slices: 101, 100, 100
  cfg.ppo.minibatch_size = 64;
  cfg.ppo.epochs = 2;
  cfg.ppo.normalize_rewards = true;
  cfg.policy.hidden_sizes = {16, 16};
  return cfg;
}

struct RunResult {
  Eigen::VectorXf parameters;
  Eigen::VectorXd normalizer_mean;
  std::vector<double> returns;
  long long env_steps = 0;
};

RunResult train(Trainer& trainer, int iterations) {
  RunResult r;
  for (int i = 0; i < iterations; ++i) r.returns.push_back(trainer.iterate().mean_episode_return);
  r.parameters = trainer.policy().parameters();
  r.normalizer_mean = trainer.policy().normalizer().mean();
  r.env_steps = trainer.envSteps();
  return r;
}

template <typename V>
bool sameBits(const V& a, const V& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

}  // namespace

TEST(RemoteSlices, RunWithRemoteWorkersIsBitIdenticalToThreadedRun) {
  const TrainerConfig cfg = pendulumConfig();
  std::vector<std::unique_ptr<rcbc::envs::Env>> threaded_envs;
  for (int i = 0; i < 3; ++i)
    threaded_envs.push_back(rcbc::envs::makeEnv("inverted_pendulum", {}, RCBC_SOURCE_DIR));
  Trainer threaded({threaded_envs[0].get(), threaded_envs[1].get(), threaded_envs[2].get()}, cfg);
  const RunResult a = train(threaded, 4);

  auto env0 = rcbc::envs::makeEnv("inverted_pendulum", {}, RCBC_SOURCE_DIR);
  InProcessWorkers workers("inverted_pendulum", 2, 1, cfg);
  Trainer remote({env0.get()}, cfg, nullptr, &workers);
  EXPECT_EQ(remote.numEnvs(), 3);
  const RunResult b = train(remote, 4);

  EXPECT_EQ(workers.requests, 4);
  EXPECT_EQ(remote.slicesCollectedLocally(), 0);
  EXPECT_EQ(a.env_steps, b.env_steps);
  EXPECT_TRUE(sameBits(a.parameters, b.parameters)) << "policy parameters differ";
  EXPECT_TRUE(sameBits(a.normalizer_mean, b.normalizer_mean)) << "observation normaliser differs";
  ASSERT_EQ(a.returns.size(), b.returns.size());
  for (std::size_t i = 0; i < a.returns.size(); ++i) {
    if (std::isnan(a.returns[i])) {
      EXPECT_TRUE(std::isnan(b.returns[i])) << "iteration " << i + 1;
    } else {
      EXPECT_EQ(a.returns[i], b.returns[i]) << "iteration " << i + 1;
    }
  }
}

TEST(RemoteSlices, GridWorldRunWithARemoteWorkerIsBitIdenticalToThreadedRun) {
  // Discrete actions (Grid-World).
  TrainerConfig cfg;
  cfg.algorithm = "ppo";
  cfg.seed = 3;
  cfg.ppo.steps_per_iteration = 200;
  cfg.ppo.minibatch_size = 50;
  cfg.ppo.epochs = 1;
  auto g0 = rcbc::envs::makeEnv("gridworld", {}, RCBC_SOURCE_DIR);
  auto g1 = rcbc::envs::makeEnv("gridworld", {}, RCBC_SOURCE_DIR);
  Trainer threaded({g0.get(), g1.get()}, cfg);
  const RunResult a = train(threaded, 3);
  auto h0 = rcbc::envs::makeEnv("gridworld", {}, RCBC_SOURCE_DIR);
  InProcessWorkers workers("gridworld", 1, 1, cfg);
  Trainer remote({h0.get()}, cfg, nullptr, &workers);
  const RunResult b = train(remote, 3);
  EXPECT_TRUE(sameBits(a.parameters, b.parameters));
}

TEST(RemoteSlices, MissingSliceIsCollectedLocallyAndTrainingGoesOn) {
  const TrainerConfig cfg = pendulumConfig();
  auto env0 = rcbc::envs::makeEnv("inverted_pendulum", {}, RCBC_SOURCE_DIR);
  InProcessWorkers workers("inverted_pendulum", 2, 1, cfg);
  workers.drop_worker = 1;
  workers.drop_at_request = 2;
  Trainer remote({env0.get()}, cfg, nullptr, &workers);
  const RunResult r = train(remote, 3);
  EXPECT_EQ(remote.slicesCollectedLocally(), 1);
  EXPECT_EQ(r.env_steps, 3 * 301);
  for (int i = 0; i < r.parameters.size(); ++i) ASSERT_TRUE(std::isfinite(r.parameters[i])) << i;
  // Not the threaded run any more: the local env collected slot 2's steps of iteration 2.
  std::vector<std::unique_ptr<rcbc::envs::Env>> threaded_envs;
  for (int i = 0; i < 3; ++i)
    threaded_envs.push_back(rcbc::envs::makeEnv("inverted_pendulum", {}, RCBC_SOURCE_DIR));
  Trainer threaded({threaded_envs[0].get(), threaded_envs[1].get(), threaded_envs[2].get()}, cfg);
  EXPECT_FALSE(sameBits(train(threaded, 3).parameters, r.parameters));
}

TEST(RemoteSlices, HooksRemoteWorkersCannotRunAreRefusedAtConstruction) {
  TrainerConfig cfg = pendulumConfig();
  cfg.algorithm = "ppo_rs";
  cfg.reward_shaping = [](const rcbc::envs::Step&) { return 0.1; };
  auto env0 = rcbc::envs::makeEnv("inverted_pendulum", {}, RCBC_SOURCE_DIR);
  InProcessWorkers workers("inverted_pendulum", 1, 1, cfg);
  try {
    Trainer remote({env0.get()}, cfg, nullptr, &workers);
    FAIL() << "ppo_rs with remote workers was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("reward bonus"), std::string::npos) << e.what();
  }
}
