#include "rcbc/envs/env_factory.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "rcbc/envs/grid_world.h"
#include "rcbc/envs/mujoco_pendulum.h"
#include "rcbc/envs/torcs_env.h"

namespace rcbc::envs {

namespace {
std::string resolve(const std::string& path, const std::string& base_dir) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? path : (std::filesystem::path(base_dir) / p).string();
}

void checkOptions(const std::string& env, const EnvOptions& options, const std::set<std::string>& known) {
  for (const auto& [key, value] : options) {
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw std::invalid_argument("env '" + env + "': unknown option '" + key + "' (known: " + list + ")");
    }
  }
}

std::string option(const EnvOptions& options, const std::string& key, const std::string& fallback) {
  const auto it = options.find(key);
  return it == options.end() ? fallback : it->second;
}

double number(const std::string& env, const EnvOptions& options, const std::string& key, double fallback) {
  const auto it = options.find(key);
  if (it == options.end()) return fallback;
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(it->second, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != it->second.size() || !std::isfinite(v)) {
    throw std::invalid_argument("env '" + env + "': option '" + key + "' = '" + it->second +
                                "' is not a number");
  }
  return v;
}
}  // namespace

std::unique_ptr<Env> makeEnv(const std::string& name, const EnvOptions& options,
                             const std::string& base_dir) {
  if (name == "gridworld") {
    checkOptions(name, options, {"layout"});
    return std::make_unique<GridWorld>(GridWorldLayout::fromFile(
        resolve(option(options, "layout", "config/gridworld/two_doors.txt"), base_dir)));
  }
  if (name == "inverted_pendulum" || name == "inverted_double_pendulum") {
    checkOptions(name, options, {"model", "target", "max_episode_steps"});
    const bool single = name == "inverted_pendulum";
    const std::string model =
        options.count("model")
            ? resolve(options.at("model"), base_dir)
            : mujocoModelPath(single ? "inverted_pendulum.xml" : "inverted_double_pendulum.xml");
    const double target =
        number(name, options, "target",
               single ? InvertedPendulumEnv::kDefaultTargetX : InvertedDoublePendulumEnv::kDefaultTargetX);
    const int steps = static_cast<int>(number(name, options, "max_episode_steps", 1000));
    if (single) return std::make_unique<InvertedPendulumEnv>(model, target, steps);
    return std::make_unique<InvertedDoublePendulumEnv>(model, target, steps);
  }
  if (name == "torcs") {
    // TORCS launched by the env itself (TorcsEnvConfig::launch), console mode.
    checkOptions(name, options, {"track", "track_category", "race_laps", "max_laps", "max_steps", "port"});
    TorcsEnvConfig config;
    torcs::TorcsLaunchOptions launch;
    launch.track_name = option(options, "track", launch.track_name);
    launch.track_category = option(options, "track_category", launch.track_category);
    launch.laps = static_cast<int>(number(name, options, "race_laps", launch.laps));
    launch.base_port = static_cast<int>(number(name, options, "port", launch.base_port));
    config.max_laps = static_cast<int>(number(name, options, "max_laps", config.max_laps));
    config.max_steps = static_cast<int>(number(name, options, "max_steps", config.max_steps));
    config.launch = launch;
    return std::make_unique<TorcsEnv>(std::move(config));
  }
  throw std::invalid_argument("unknown env '" + name +
                              "' (known: gridworld, inverted_pendulum, inverted_double_pendulum, torcs)");
}

std::function<double(const Step&)> makeDistanceShaping(const Env& env, const std::string& metric, double weight,
                                                       double scale) {
  const auto names = env.metricNames();
  const auto it = std::find(names.begin(), names.end(), metric);
  if (it == names.end()) {
    throw std::invalid_argument("reward shaping: env '" + env.name() + "' has no metric '" + metric + "'");
  }
  if (!(scale > 0) || !std::isfinite(weight)) {
    throw std::invalid_argument("reward shaping: scale must be > 0 and weight finite");
  }
  const std::size_t index = static_cast<std::size_t>(it - names.begin());
  return [index, weight, scale](const Step& step) {
    return weight * std::max(0.0, 1.0 - step.metrics[index] / scale);
  };
}

}  // namespace rcbc::envs
