#include "rcbc/envs/env_factory.h"

#include <filesystem>
#include <set>
#include <stdexcept>

#include "rcbc/envs/grid_world.h"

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
}  // namespace

std::unique_ptr<Env> makeEnv(const std::string& name, const EnvOptions& options, const std::string& base_dir) {
  if (name == "gridworld") {
    checkOptions(name, options, {"layout"});
    return std::make_unique<GridWorld>(
        GridWorldLayout::fromFile(resolve(option(options, "layout", "config/gridworld/two_doors.txt"), base_dir)));
  }
  throw std::invalid_argument("unknown env '" + name + "' (known: gridworld)");
}

}  // namespace rcbc::envs
