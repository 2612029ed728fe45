#pragma once
// Checkpoints for the policy rostests, made with the real classes: a policy over TorcsEnv's
// observation/action spec (as Trainer::save writes it for env torcs, without needing TORCS)
// and a real Trainer's checkpoint of another env.
#include <filesystem>
#include <string>

#include "rcbc/envs/env_factory.h"
#include "rcbc/envs/torcs_env.h"
#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/actor_critic.h"
#include "rcbc/rl/trainer.h"

inline std::string policyTestDir() {
  const auto dir =
      std::filesystem::temp_directory_path() / ("rcbc_policy_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

// A randomly initialised TORCS-spec policy with metadata like Trainer::save's.
inline std::string writeTorcsPolicy(const std::string& name, double alpha, bool alpha_conditioned,
                                    std::uint64_t seed, const std::string& alpha_samples = "") {
  rcbc::rl::ActorCriticConfig config;
  config.hidden_sizes = {32, 32};
  config.alpha_conditioned = alpha_conditioned;
  rcbc::Rng rng(seed);
  const Eigen::VectorXd obs_lo = Eigen::VectorXd::Constant(rcbc::envs::kTorcsObservationSize, -1e9);
  const Eigen::VectorXd obs_hi = -obs_lo;
  rcbc::rl::Policy policy(rcbc::envs::Space::box(obs_lo, obs_hi),
                          rcbc::envs::Space::box(Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(1, 1, 1)), config,
                          rng);
  policy.setAlpha(alpha);
  rcbc::nn::Checkpoint cp;
  policy.save(cp, "policy/");
  cp.setMeta("env", "torcs");
  cp.setMeta("algorithm", "rcbc");
  cp.setMeta("alpha", alpha);
  cp.setMeta("alpha_conditioned", alpha_conditioned ? "true" : "false");
  if (!alpha_samples.empty()) cp.setMeta("alpha_samples", alpha_samples);
  const std::string path = (std::filesystem::path(policyTestDir()) / name).string();
  cp.save(path);
  return path;
}

// A real (untrained) Trainer checkpoint of InvertedPendulum: 4 observations, 1 action.
inline std::string writePendulumCheckpoint(const std::string& name) {
  auto env = rcbc::envs::makeEnv("inverted_pendulum", {}, RCBC_SOURCE_DIR);
  rcbc::rl::TrainerConfig config;
  rcbc::rl::Trainer trainer(*env, config);
  const std::string path = (std::filesystem::path(policyTestDir()) / name).string();
  trainer.save(path);
  return path;
}
