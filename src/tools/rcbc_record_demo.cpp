// Records ONE demonstration trajectory that satisfies the reward constraint (paper section 4.2:
// "one demonstration trajectory that satisfies the constraint ... by a policy trained with PPO
// and reward shaping"), and writes it as rcbc/Transition messages to a bag.
//
//   rosrun rcbc rcbc_record_demo config/experiments/inverted_pendulum_demo.yaml
//          [--output bags/inverted_pendulum_demo.bag] [--checkpoint FILE] [--save-checkpoint FILE]
//          [--seed N] [--iterations N]
//   rosrun rcbc rcbc_record_demo --export-text BAG TXT
//
// --export-text writes a bag's pairs as text (the fixture test/data/*_demo.txt that the core
// tests and benchmarks read without rosbag): a header line "# rcbc demonstration <pairs>
// <observation size> <action size>", then one line per pair: observation, action, reward, done.
//
// The YAML uses rcbc_experiment's layout (name, env, iterations, seeds, common, methods) with
// exactly one method (normally PPO+RS with `shaping`), plus a `demo` section:
//   demo: {output: <bag>, alpha: <a>, r_max: <R>, max_distance: <d>, metric: distance_to_target,
//          attempts: <episodes per check>, check_every: <iterations>, max_steps: <steps>}
// A trajectory qualifies when its return >= alpha * r_max AND the mean of `metric` over its
// steps < max_distance. With --checkpoint, the trainer (same config) is loaded from that file
// (Trainer::load) and only rolled out; otherwise it is trained from scratch with the first
// seed, and every check_every iterations `attempts` deterministic episodes (reset seeds
// deriveSeed(seed, 5000 + k)) are tried; the first qualifying one is written and training
// stops. Exit status 1 when none qualified within `iterations`.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "rcbc/envs/env_factory.h"
#include "rcbc/rl/trainer.h"
#include "rcbc/rl/trainer_options.h"
#include "rcbc/ros/transition_bag.h"
#include "rcbc/tools/command_line.h"
#include "rcbc/tools/yaml_options.h"

namespace fs = std::filesystem;

namespace {

struct DemoSpec {
  std::string env_name;
  rcbc::envs::EnvOptions env_options;
  std::map<std::string, std::string> options;  // dotted trainer options
  std::string shaping_metric;
  double shaping_weight = 1.0, shaping_scale = 1.0;
  int iterations = 100;
  std::uint64_t seed = 1;
  std::string output;
  double alpha = 0.95, r_max = 1000.0, max_distance = 0.05;
  std::string metric = "distance_to_target";
  int attempts = 5, check_every = 5, max_steps = 1000;
};

DemoSpec loadSpec(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("demo file " + path + ": " + e.what());
  }
  auto need = [&](const YAML::Node& parent, const char* key) {
    if (!parent[key]) throw std::runtime_error("demo file " + path + ": missing required key '" + key + "'");
    return parent[key];
  };
  DemoSpec s;
  const YAML::Node env = need(root, "env");
  s.env_name = need(env, "name").as<std::string>();
  for (const auto& kv : env) {
    if (kv.first.as<std::string>() != "name")
      s.env_options[kv.first.as<std::string>()] = kv.second.as<std::string>();
  }
  s.iterations = need(root, "iterations").as<int>();
  if (root["seeds"] && root["seeds"].size() > 0) s.seed = root["seeds"][0].as<std::uint64_t>();
  if (root["common"]) rcbc::tools::flattenYaml(root["common"], "", s.options);
  const YAML::Node methods = need(root, "methods");
  if (!methods.IsSequence() || methods.size() != 1) {
    throw std::runtime_error("demo file " + path +
                             ": 'methods' must hold exactly one method (the demonstrator)");
  }
  for (const auto& kv : methods[0]) {
    const std::string key = kv.first.as<std::string>();
    if (key == "name") continue;
    if (key == "shaping") {
      s.shaping_metric = need(kv.second, "metric").as<std::string>();
      if (kv.second["weight"]) s.shaping_weight = kv.second["weight"].as<double>();
      if (kv.second["scale"]) s.shaping_scale = kv.second["scale"].as<double>();
      continue;
    }
    std::map<std::string, std::string> own;
    rcbc::tools::flattenYaml(kv.second, key + ".", own);
    for (auto& [k, v] : own) s.options[k] = v;
  }
  const YAML::Node demo = need(root, "demo");
  s.output = need(demo, "output").as<std::string>();
  s.alpha = need(demo, "alpha").as<double>();
  s.r_max = need(demo, "r_max").as<double>();
  s.max_distance = need(demo, "max_distance").as<double>();
  if (demo["metric"]) s.metric = demo["metric"].as<std::string>();
  if (demo["attempts"]) s.attempts = demo["attempts"].as<int>();
  if (demo["check_every"]) s.check_every = demo["check_every"].as<int>();
  if (demo["max_steps"]) s.max_steps = demo["max_steps"].as<int>();
  if (s.attempts < 1 || s.check_every < 1 || s.max_steps < 1) {
    throw std::runtime_error("demo file " + path + ": demo.attempts, check_every and max_steps must be >= 1");
  }
  return s;
}

struct Rollout {
  rcbc::data::DemonstrationDataset pairs;
  double ret = 0.0;
  double mean_metric = 0.0;
  double final_metric = 0.0;
  int length = 0;
};

// One deterministic episode; the stored action is the one the env received (clipped mean).
Rollout rollOut(const rcbc::rl::Policy& policy, rcbc::envs::Env& env, std::uint64_t seed, int metric_index,
                int max_steps) {
  Rollout r;
  r.pairs = rcbc::data::DemonstrationDataset(env.observationSpace().size, env.actionSpace().vectorSize());
  rcbc::Rng rng(seed);
  rcbc::envs::Step step;
  env.reset(rng, step);
  double metric_sum = 0.0;
  while (true) {
    const Eigen::VectorXd obs = step.observation;
    const Eigen::VectorXd action = policy.actDeterministic(obs);
    env.step(action, step);
    ++r.length;
    r.ret += step.reward;
    r.final_metric = step.metrics[metric_index];
    metric_sum += r.final_metric;
    const bool last = step.done() || r.length >= max_steps;
    r.pairs.add(obs, action, step.reward, last);
    if (last) break;
  }
  r.mean_metric = metric_sum / r.length;
  return r;
}

void exportText(const std::string& bag, const std::string& text) {
  const auto demo = rcbc_ros::readTransitionBag(bag);
  std::ofstream out(text);
  if (!out) throw std::runtime_error("cannot write " + text);
  out << "# rcbc demonstration " << demo.size() << " " << demo.observationSize() << " " << demo.actionSize()
      << "  (from " << fs::path(bag).filename().string()
      << "; per line: observation, action, reward, done)\n";
  out << std::setprecision(17);
  for (int i = 0; i < demo.size(); ++i) {
    for (int k = 0; k < demo.observationSize(); ++k) out << demo.observations()(k, i) << " ";
    for (int k = 0; k < demo.actionSize(); ++k) out << demo.actions()(k, i) << " ";
    out << demo.rewards()[i] << " " << (demo.dones()[i] ? 1 : 0) << "\n";
  }
  if (!out) throw std::runtime_error("writing " + text + " failed");
  std::cout << "wrote " << demo.size() << " pairs of " << bag << " to " << text << std::endl;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Trains a demonstrator (PPO+RS by default) until a deterministic rollout satisfies the demo's "
      "constraint, and writes that ONE trajectory as a Transition bag.",
      "rcbc_record_demo"};
  std::string file, output, checkpoint, save_checkpoint;
  std::uint64_t seed_option = 0;
  int iterations = 0;
  std::vector<std::string> export_text;
  app.add_option("demo", file, "demonstration YAML (config/experiments/*_demo.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--output", output,
                 "bag to write (default: the YAML's demo.output, relative to the package)");
  app.add_option("--checkpoint", checkpoint, "start from this demonstrator checkpoint instead of training")
      ->check(CLI::ExistingFile);
  app.add_option("--save-checkpoint", save_checkpoint, "save the demonstrator here");
  app.add_option("--seed", seed_option, "seed (default: the YAML's)")->check(CLI::NonNegativeNumber);
  app.add_option("--iterations", iterations, "training iterations (default: the YAML's)")
      ->check(CLI::PositiveNumber);
  app.add_option("--export-text", export_text,
                 "BAG TXT: write a bag's pairs as text (the unit tests' fixtures)")
      ->expected(2);
  if (const int status = rcbc::tools::parseCommandLine(app, argc, argv); status >= 0) return status;
  if (export_text.empty() == file.empty()) {
    std::cerr << "rcbc_record_demo: give a demo YAML or --export-text BAG TXT (see --help)" << std::endl;
    return 2;
  }
  try {
    if (!export_text.empty()) {
      exportText(export_text[0], export_text[1]);
      return 0;
    }
    DemoSpec spec = loadSpec(file);
    std::string base_dir = fs::absolute(file).parent_path().parent_path().parent_path().string();
    if (const char* dir = std::getenv("RCBC_PACKAGE_DIR")) base_dir = dir;
    // demo.output is relative to the package directory, --output to the working directory.
    if (!fs::path(spec.output).is_absolute()) spec.output = (fs::path(base_dir) / spec.output).string();
    if (!output.empty()) spec.output = output;
    if (app.count("--seed")) spec.seed = seed_option;
    if (iterations > 0) spec.iterations = iterations;

    rcbc::rl::TrainerConfig config;
    for (const auto& [k, v] : spec.options) rcbc::rl::setTrainerOption(config, k, v);
    config.seed = spec.seed;
    auto env = rcbc::envs::makeEnv(spec.env_name, spec.env_options, base_dir);
    auto eval_env = rcbc::envs::makeEnv(spec.env_name, spec.env_options, base_dir);
    const auto names = env->metricNames();
    const auto found = std::find(names.begin(), names.end(), spec.metric);
    if (found == names.end())
      throw std::runtime_error("env " + env->name() + " has no metric '" + spec.metric + "'");
    const int metric_index = static_cast<int>(found - names.begin());
    if (!spec.shaping_metric.empty()) {
      config.reward_shaping =
          rcbc::envs::makeDistanceShaping(*env, spec.shaping_metric, spec.shaping_weight, spec.shaping_scale);
    }
    rcbc::rl::Trainer trainer(*env, config);
    const double threshold = spec.alpha * spec.r_max;
    std::cout << "demonstrator: " << config.algorithm << " on " << env->name()
              << ", seed " << spec.seed << "; constraint: return >= " << spec.alpha << " * " << spec.r_max
              << " = " << threshold << " and mean " << spec.metric << " < " << spec.max_distance << std::endl;

    long long checks = 0;
    auto tryRollouts = [&]() -> bool {
      for (int k = 0; k < spec.attempts; ++k) {
        const std::uint64_t seed = rcbc::deriveSeed(spec.seed, 5000 + static_cast<std::uint64_t>(checks++));
        Rollout r = rollOut(trainer.policy(), *eval_env, seed, metric_index, spec.max_steps);
        const bool ok = r.ret >= threshold && r.mean_metric < spec.max_distance;
        std::cout << "  rollout (reset seed " << seed << "): return " << r.ret << ", length " << r.length
                  << ", mean " << spec.metric << " " << r.mean_metric << ", final " << r.final_metric
                  << (ok ? "  -> satisfies the constraint" : "") << std::endl;
        if (!ok) continue;
        rcbc_ros::writeTransitionBag(spec.output, r.pairs);
        std::cout << "wrote " << r.pairs.size() << " transitions (return " << r.ret << ", mean "
                  << spec.metric << " " << r.mean_metric << ", after " << trainer.envSteps()
                  << " training env steps) to " << spec.output << std::endl;
        return true;
      }
      return false;
    };

    bool written = false;
    if (!checkpoint.empty()) {
      trainer.load(checkpoint);
      std::cout << "loaded " << checkpoint << " (" << trainer.envSteps() << " env steps)" << std::endl;
      written = tryRollouts();
    } else {
      for (int it = 1; it <= spec.iterations && !written; ++it) {
        const auto s = trainer.iterate();
        const double d = s.metric_means.empty() ? NAN : s.metric_means[metric_index];
        std::cout << "iteration " << s.iteration << "  env steps " << s.env_steps << "  return "
                  << s.mean_episode_return << "  " << spec.metric << " " << d << std::endl;
        if (it % spec.check_every == 0) written = tryRollouts();
      }
    }
    if (!save_checkpoint.empty()) {
      trainer.save(save_checkpoint, {{"demo_file", file}});
      std::cout << "saved the demonstrator to " << save_checkpoint << std::endl;
    }
    if (!written) {
      std::cerr << "rcbc_record_demo: no rollout satisfied the constraint; nothing written (train longer: "
                   "--iterations, or relax demo.max_distance / demo.alpha in "
                << file << ")" << std::endl;
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "rcbc_record_demo: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
