// End-to-end PPO throughput (collection + updates, one thread) on InvertedPendulum-v4 with the
// SB3/CleanRL PPO defaults (2048 steps, minibatch 64, 10 epochs, 64-64 tanh). Usage:
//   ppo_throughput [iterations=10] [seed=1] [single|double]
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "rcbc/envs/mujoco_pendulum.h"
#include "rcbc/rl/trainer.h"

int main(int argc, char** argv) {
  const int iterations = argc > 1 ? std::atoi(argv[1]) : 10;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  const std::string which = argc > 3 ? argv[3] : "single";
  std::unique_ptr<rcbc::envs::MujocoPendulumEnv> env_ptr;
  if (which == "double") {
    env_ptr = std::make_unique<rcbc::envs::InvertedDoublePendulumEnv>();
  } else {
    env_ptr = std::make_unique<rcbc::envs::InvertedPendulumEnv>();
  }
  rcbc::envs::Env& env = *env_ptr;
  rcbc::rl::TrainerConfig cfg;
  cfg.seed = seed;
  rcbc::rl::Trainer trainer(env, cfg);
  double collect = 0, update = 0;
  long long steps = 0;
  for (int i = 0; i < iterations; ++i) {
    const auto s = trainer.iterate();
    collect += s.collect_seconds;
    update += s.update_seconds;
    steps += cfg.ppo.steps_per_iteration;
    std::printf("iteration %3d  steps %7lld  return %7.1f  episodes %4d  %8.0f steps/s\n", s.iteration,
                s.env_steps, s.mean_episode_return, s.episodes, s.steps_per_second);
  }
  std::printf("%s PPO end-to-end: %.0f env steps/s (collection %.0f steps/s, %.2f s; updates %.2f s)\n",
              env.name().c_str(), steps / (collect + update), steps / collect, collect, update);
  return 0;
}
