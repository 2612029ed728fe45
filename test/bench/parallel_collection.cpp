// Parallel experience collection (rcbc::rl::Trainer with N envs, one thread each): training
// env steps per second with 1 and 2 workers, in one run, on TORCS (each worker's env starts its
// own TORCS 1.3.7 in console mode, ports base + i, as trainer_node's ~num_workers does) and on
// InvertedPendulum (physics only, no TORCS).
//
//   parallel_collection [iterations = 4] [base port = 3401]
//
// Trainer settings: config/train_torcs.yaml's network and PPO (4096 steps per iteration,
// minibatch 64, 10 epochs), algorithm ppo (the collection does not depend on the algorithm);
// TORCS episodes of 4000 steps on g-track-1. One warm-up iteration (TORCS start-up) is not
// timed. Prints per worker count: collection steps/s, update seconds, end-to-end steps/s
// (wall clock), and the speed-ups of 2 workers over 1. The machine is shared: the load average
// is printed before and after.
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "rcbc/envs/env_factory.h"
#include "rcbc/rl/trainer.h"
#include "rcbc/rl/trainer_options.h"

namespace {

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

struct Figures {
  long long steps = 0;
  double collect = 0.0, update = 0.0;
  double collectRate() const { return collect > 0 ? steps / collect : 0.0; }
  double endToEnd() const { return collect + update > 0 ? steps / (collect + update) : 0.0; }
};

rcbc::rl::TrainerConfig torcsTrainerConfig() {
  rcbc::rl::TrainerConfig c;
  for (const auto& [k, v] :
       std::vector<std::pair<std::string, std::string>>{{"algorithm", "ppo"},
                                                        {"seed", "1"},
                                                        {"policy.hidden_sizes", "64,64"},
                                                        {"policy.activation", "tanh"},
                                                        {"ppo.steps_per_iteration", "4096"},
                                                        {"ppo.minibatch_size", "64"},
                                                        {"ppo.epochs", "10"},
                                                        {"ppo.learning_rate", "0.0003"},
                                                        {"ppo.normalize_rewards", "true"}}) {
    rcbc::rl::setTrainerOption(c, k, v);
  }
  return c;
}

Figures measure(const std::string& env_name, rcbc::envs::EnvOptions options, int workers, int port,
                int iterations) {
  std::vector<std::unique_ptr<rcbc::envs::Env>> owned;
  std::vector<rcbc::envs::Env*> envs;
  for (int i = 0; i < workers; ++i) {
    if (env_name == "torcs") options["port"] = std::to_string(port + i);
    owned.push_back(rcbc::envs::makeEnv(env_name, options, RCBC_SOURCE_DIR));
    envs.push_back(owned.back().get());
  }
  rcbc::rl::Trainer trainer(envs, torcsTrainerConfig());
  trainer.iterate();  // warm-up: TORCS start-up and handshake, first allocations
  Figures f;
  for (int i = 0; i < iterations; ++i) {
    const auto s = trainer.iterate();
    f.steps += trainer.config().ppo.steps_per_iteration;
    f.collect += s.collect_seconds;
    f.update += s.update_seconds;
  }
  return f;
}

void report(const char* what, int iterations, const Figures& one, const Figures& two) {
  for (const auto& [n, f] : {std::pair<int, const Figures&>{1, one}, {2, two}}) {
    std::printf(
        "%s, %d worker%s: %lld steps in %d iterations; collection %.0f steps/s (%.2f s), updates %.2f s, "
        "end-to-end %.0f steps/s\n",
        what, n, n > 1 ? "s" : "", f.steps, iterations, f.collectRate(), f.collect, f.update, f.endToEnd());
  }
  std::printf("%s: speed-up of 2 workers over 1: collection %.2fx, end-to-end %.2fx\n", what,
              two.collectRate() / one.collectRate(), two.endToEnd() / one.endToEnd());
}

}  // namespace

int main(int argc, char** argv) {
  const int iterations = argc > 1 ? std::stoi(argv[1]) : 4;
  const int port = argc > 2 ? std::stoi(argv[2]) : 3401;
  if (iterations <= 0 || port <= 0 || port > 65000) {
    std::fprintf(stderr, "usage: parallel_collection [iterations > 0] [base port]\n");
    return 2;
  }
  std::printf("%u CPU cores; load average before: %s\n", std::thread::hardware_concurrency(),
              loadAverage().c_str());
  try {
    const rcbc::envs::EnvOptions torcs{{"track", "g-track-1"}, {"max_laps", "0"}, {"max_steps", "4000"}};
    const Figures t1 = measure("torcs", torcs, 1, port, iterations);
    const Figures t2 = measure("torcs", torcs, 2, port + 10, iterations);
    report("TORCS", iterations, t1, t2);
    const Figures p1 = measure("inverted_pendulum", {}, 1, 0, iterations);
    const Figures p2 = measure("inverted_pendulum", {}, 2, 0, iterations);
    report("InvertedPendulum", iterations, p1, p2);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parallel_collection: %s\n", e.what());
    return 1;
  }
  std::printf("load average after: %s\n", loadAverage().c_str());
  return 0;
}
