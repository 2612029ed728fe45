#pragma once
// Reads a demonstration exported from a shipped bag by `rcbc_record_demo --export-text`
// (test/data/*_demo.txt), so core tests and benchmarks use the same trajectory as the
// experiments without linking rosbag.
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "rcbc/data/demonstration_dataset.h"
#include "rcbc/rl/trainer_options.h"

namespace rcbc::test {

inline data::DemonstrationDataset readDemoText(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("demo fixture " + path +
                             " not found (regenerate it: rcbc_record_demo --export-text)");
  std::string line, tag1, tag2;
  int pairs = 0, obs = 0, act = 0;
  std::getline(in, line);
  std::istringstream header(line);
  header >> tag1 >> tag1 >> tag2 >> pairs >> obs >> act;
  if (tag1 != "rcbc" || tag2 != "demonstration" || pairs <= 0 || obs <= 0 || act <= 0) {
    throw std::runtime_error("demo fixture " + path + ": bad header line '" + line + "'");
  }
  data::DemonstrationDataset demo(obs, act);
  Eigen::VectorXd o(obs), a(act);
  for (int i = 0; i < pairs; ++i) {
    if (!std::getline(in, line))
      throw std::runtime_error("demo fixture " + path + ": truncated at pair " + std::to_string(i));
    std::istringstream row(line);
    double reward = 0;
    int done = 0;
    for (int k = 0; k < obs; ++k) row >> o[k];
    for (int k = 0; k < act; ++k) row >> a[k];
    row >> reward >> done;
    if (!row) throw std::runtime_error("demo fixture " + path + ": bad line " + std::to_string(i + 2));
    demo.add(o, a, reward, done != 0);
  }
  return demo;
}

// The trainer settings of config/experiments/inverted_pendulum.yaml (common + the method),
// the one copy the core test and the throughput benchmark share: keep it in sync with the YAML.
inline rl::TrainerConfig invertedPendulumExperimentConfig(const std::string& algorithm, std::uint64_t seed) {
  rl::TrainerConfig c;
  for (const auto& [k, v] :
       std::vector<std::pair<std::string, std::string>>{{"algorithm", algorithm},
                                                        {"policy.hidden_sizes", "64,64"},
                                                        {"policy.activation", "tanh"},
                                                        {"ppo.steps_per_iteration", "2048"},
                                                        {"ppo.minibatch_size", "256"},
                                                        {"ppo.epochs", "4"},
                                                        {"ppo.learning_rate", "0.001"},
                                                        {"ppo.normalize_rewards", "true"},
                                                        {"rcbc.alpha", "0.5"},
                                                        {"rcbc.r_max", "1000"},
                                                        {"rcbc.bc_minibatch_size", "64"},
                                                        {"rcbc.lagrange.initial", "0"},
                                                        {"rcbc.lagrange.learning_rate", "0.2"}}) {
    rl::setTrainerOption(c, k, v);
  }
  c.seed = seed;
  return c;
}

}  // namespace rcbc::test
