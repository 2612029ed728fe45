#pragma once
// Builds an environment by name from string options, for the experiment runner and
// trainer_node: one place that knows every environment and its option names.
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "rcbc/envs/env.h"

namespace rcbc::envs {

using EnvOptions = std::map<std::string, std::string>;

// name and options:
//   "gridworld"                 layout (path, default config/gridworld/two_doors.txt)
//   "inverted_pendulum"         model (MJCF path), target (cart x, default 0.5), max_episode_steps (1000)
//   "inverted_double_pendulum"  model, target (default 0.3), max_episode_steps (1000)
//   "torcs"                     TORCS started by the env (console mode): track (g-track-1),
//                               track_category (road), race_laps (20: TORCS's race, restarted
//                               per episode), max_laps (1 per episode), max_steps (20000),
//                               port (3001)
// Relative paths are taken from `base_dir` (the package directory). Throws std::invalid_argument for an unknown name
// or option, naming it and the known ones.
std::unique_ptr<Env> makeEnv(const std::string& name, const EnvOptions& options, const std::string& base_dir);

// The PPO+RS shaping bonus (paper section 4.2: "a bonus when the pendulum reaches the target
// position"): weight * max(0, 1 - d / scale), d the env metric `metric` (e.g.
// "distance_to_target"). Linear rather than a narrow bump so PPO gets a gradient from the
// start (d = scale at the centre of the rail when scale = |target|). Throws
// std::invalid_argument if the env has no such metric or scale <= 0.
std::function<double(const Step&)> makeDistanceShaping(const Env& env, const std::string& metric, double weight,
                                                       double scale);

}  // namespace rcbc::envs
