// rcbc_evaluate: deterministic episodes of checkpoints on an env, one CSV row per checkpoint and
// alpha: which of a run's checkpoints drives, how fast and how smoothly, without ROS.
//
//   rosrun rcbc rcbc_evaluate runs/ppo_iter*.ckpt --env torcs --option max_steps=4000 --option port=3401
//   rosrun rcbc rcbc_evaluate runs/rcbc_conditioned.ckpt --alpha 0,0.5,1
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "rcbc/envs/env_factory.h"
#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/evaluation.h"
#include "rcbc/tools/command_line.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  CLI::App app{
      "Deterministic episodes (mean action) of checkpoints on an env; prints CSV: checkpoint, alpha, "
      "episode, return, length and the env's metrics (mean over the episode's steps).",
      "rcbc_evaluate"};
  std::vector<std::string> checkpoints;
  std::string env_name = "torcs";
  std::vector<std::string> options;
  std::vector<double> alphas;
  int episodes = 1;
  int max_steps = 4000;
  std::uint64_t seed = 1;
  app.add_option("checkpoints", checkpoints, "checkpoints written by trainer_node or rcbc_experiment")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--env", env_name, "env (torcs, gridworld, inverted_pendulum, inverted_double_pendulum)")
      ->capture_default_str();
  app.add_option("--option", options,
                 "env option KEY=VALUE, repeatable (torcs: track, port, max_steps, ...)");
  app.add_option(
         "--alpha", alphas,
         "alphas to drive an alpha-conditioned checkpoint at, e.g. 0,0.5,1 (default: the checkpoint's)")
      ->delimiter(',');
  app.add_option("--episodes", episodes, "episodes per checkpoint and alpha")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-steps", max_steps, "steps per episode at most (0: the env's end only)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--seed", seed, "seed of the env resets")->capture_default_str();
  if (const int status = rcbc::tools::parseCommandLine(app, argc, argv); status >= 0) return status;
  try {
    rcbc::envs::EnvOptions env_options;
    for (const std::string& kv : options) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        throw std::invalid_argument("--option '" + kv + "' is not KEY=VALUE (e.g. --option port=3401)");
      env_options[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    const char* dir = std::getenv("RCBC_PACKAGE_DIR");
    auto env = rcbc::envs::makeEnv(env_name, env_options, dir ? dir : fs::current_path().string());
    bool header = false;
    for (const std::string& path : checkpoints) {
      rcbc::rl::Policy policy = rcbc::rl::Policy::loadFile(path);
      const std::vector<double> drive_alphas =
          policy.config().alpha_conditioned && !alphas.empty() ? alphas : std::vector<double>{policy.alpha()};
      for (double alpha : drive_alphas) {
        policy.setAlpha(alpha);
        const rcbc::rl::EvaluationResult r =
            rcbc::rl::evaluatePolicy(policy, *env, episodes, seed, max_steps);
        if (!header) {
          std::cout << "checkpoint,alpha,episode,return,length";
          for (const std::string& m : r.metric_names) std::cout << "," << m;
          std::cout << "\n";
          header = true;
        }
        for (std::size_t e = 0; e < r.returns.size(); ++e) {
          std::cout << path << "," << alpha << "," << e << "," << r.returns[e] << "," << r.lengths[e];
          for (double m : r.metric_means[e]) std::cout << "," << m;
          std::cout << std::endl;
        }
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "rcbc_evaluate: " << e.what() << std::endl;
    return 1;
  }
}
