#pragma once
// Builds an environment by name from string options, for the experiment runner and
// trainer_node: one place that knows every environment and its option names.
#include <map>
#include <memory>
#include <string>

#include "rcbc/envs/env.h"

namespace rcbc::envs {

using EnvOptions = std::map<std::string, std::string>;

// name: "gridworld" (option "layout": path of a layout file), ... Relative paths are taken
// from `base_dir` (the package directory). Throws std::invalid_argument for an unknown name
// or option, naming it and the known ones.
std::unique_ptr<Env> makeEnv(const std::string& name, const EnvOptions& options, const std::string& base_dir);

}  // namespace rcbc::envs
