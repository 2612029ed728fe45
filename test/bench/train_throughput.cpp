// Throughput on ONE core (the process pins itself to the CPU it starts on): raw
// InvertedPendulum physics (env steps with uniform random actions, resets included) and
// end-to-end RCBC training (collection + updates) with the settings of
// config/experiments/inverted_pendulum.yaml (rcbc::test::invertedPendulumExperimentConfig),
// from the shipped demonstration (test/data/inverted_pendulum_demo.txt, exported from
// bags/inverted_pendulum_demo.bag). Prints both rates per CPU second (what one dedicated core
// does; the machine is shared) and per wall second, their ratio and the load average.
//   train_throughput [iterations=20] [physics_steps=2000000] [key=value trainer options...]
#include <sched.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../unit/pendulum_demo_fixture.h"
#include "rcbc/envs/env_factory.h"
#include "rcbc/envs/mujoco_pendulum.h"
#include "rcbc/rl/trainer.h"
#include "rcbc/rl/trainer_options.h"

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU time of this process: on a shared machine the wall-clock rate depends on the other
// work, the CPU-time rate is what one dedicated core would do.
double cpuNow() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

}  // namespace

int main(int argc, char** argv) {
  const int iterations = argc > 1 ? std::atoi(argv[1]) : 20;
  const long long physics_steps = argc > 2 ? std::atoll(argv[2]) : 2000000;
  const int cpu_id = sched_getcpu();
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu_id, &set);
  if (sched_setaffinity(0, sizeof(set), &set) != 0) std::perror("sched_setaffinity");
  std::printf("pinned to CPU %d; load average before: %s\n", cpu_id, loadAverage().c_str());

  // Physics only.
  rcbc::envs::InvertedPendulumEnv env;
  rcbc::Rng rng(1);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  rcbc::envs::Step step;
  Eigen::VectorXd action(1);
  env.reset(rng, step);
  long long resets = 1;
  double t0 = now(), c0 = cpuNow();
  for (long long i = 0; i < physics_steps; ++i) {
    action[0] = u(rng);
    env.step(action, step);
    if (step.done()) {
      env.reset(rng, step);
      ++resets;
    }
  }
  const double physics_wall = now() - t0, physics_cpu = cpuNow() - c0;
  const double physics_rate = physics_steps / physics_cpu;
  std::printf(
      "raw InvertedPendulum physics: %.0f env steps per CPU second (%.0f per wall second; %lld steps, %lld "
      "episodes)\n",
      physics_rate, physics_steps / physics_wall, physics_steps, resets);

  // End-to-end RCBC training.
  rcbc::rl::TrainerConfig config = rcbc::test::invertedPendulumExperimentConfig("rcbc", 1);
  for (int i = 3; i < argc; ++i) {
    const std::string kv = argv[i];
    const auto eq = kv.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "train_throughput: expected key=value, got '%s'\n", argv[i]);
      return 2;
    }
    rcbc::rl::setTrainerOption(config, kv.substr(0, eq), kv.substr(eq + 1));
  }
  const auto demo =
      rcbc::test::readDemoText(std::string(RCBC_SOURCE_DIR) + "/test/data/inverted_pendulum_demo.txt");
  rcbc::envs::InvertedPendulumEnv train_env;
  rcbc::rl::Trainer trainer(train_env, config, &demo);
  double collect = 0, update = 0;
  rcbc::rl::IterationStats s;
  t0 = now();
  c0 = cpuNow();
  for (int i = 0; i < iterations; ++i) {
    s = trainer.iterate();
    collect += s.collect_seconds;
    update += s.update_seconds;
  }
  const double wall = now() - t0, cpu = cpuNow() - c0;
  const double train_rate = s.env_steps / cpu;
  std::printf(
      "end-to-end RCBC training: %.0f env steps per CPU second (%.0f per wall second; %lld steps, %.2f s "
      "CPU, "
      "%.2f s wall: collection %.2f s, updates %.2f s wall; %d iterations, final return %.1f, distance "
      "%.3f)\n",
      train_rate, s.env_steps / wall, s.env_steps, cpu, wall, collect, update, iterations,
      s.mean_episode_return, s.metric_means.size() > 1 ? s.metric_means[1] : NAN);
  std::printf("ratio end-to-end / physics (CPU time): %.3f\n", train_rate / physics_rate);
  std::printf("target 20000 env steps/s end-to-end (per CPU second of one core): %s; per wall second: %s\n",
              train_rate >= 20000 ? "met" : "NOT met", s.env_steps / wall >= 20000 ? "met" : "NOT met");
  std::printf("load average after: %s\n", loadAverage().c_str());
  return 0;
}
