// Raw env steps per second of the MuJoCo pendulums on one core: physics plus observation,
// reward and termination, random actions uniform over the ctrl range, resets included.
// Prints wall-clock and thread-CPU-time rates: on a shared machine the CPU-time figure is the
// one-core rate without the time other processes took.
// Usage: mujoco_steps [steps per env, default 200000]
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "rcbc/envs/mujoco_pendulum.h"

namespace {

double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

template <class E>
void run(E& env, long steps) {
  rcbc::Rng rng(1);
  rcbc::envs::Step s;
  const rcbc::envs::Space a = env.actionSpace();
  std::uniform_real_distribution<double> u(a.low[0], a.high[0]);
  Eigen::VectorXd action(1);
  long episodes = 1;
  double sum_reward = 0;
  env.reset(rng, s);
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = threadCpuSeconds();
  for (long i = 0; i < steps; ++i) {
    action[0] = u(rng);
    env.step(action, s);
    sum_reward += s.reward;
    if (s.done()) {
      env.reset(rng, s);
      ++episodes;
    }
  }
  const double cpu = threadCpuSeconds() - cpu_start;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "%-26s %8.0f env steps/s wall, %8.0f per CPU second  (%ld steps in %.2f s, %d mj_steps each, "
      "%ld episodes, %ld diverged, mean reward %.3f)\n",
      env.name().c_str(), steps / seconds, steps / cpu, steps, seconds, env.frameSkip(), episodes,
      env.divergenceCount(), sum_reward / steps);
}

}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 200000;
  if (steps <= 0) {
    std::fprintf(stderr, "usage: %s [steps per env > 0]\n", argv[0]);
    return 2;
  }
  rcbc::envs::InvertedPendulumEnv single;
  rcbc::envs::InvertedDoublePendulumEnv dbl;
  run(single, steps);
  run(dbl, steps);
  return 0;
}
