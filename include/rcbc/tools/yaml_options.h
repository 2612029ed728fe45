#pragma once
// YAML maps as dotted option keys, for the tools that read experiment files (the core takes
// options as strings: rcbc::rl::setTrainerOption). Header-only: only programs link yaml-cpp.
#include <yaml-cpp/yaml.h>

#include <map>
#include <string>

namespace rcbc::tools {

// {ppo: {gamma: 0.9}, policy: {hidden_sizes: [64, 64]}} under prefix "" gives
// "ppo.gamma" = "0.9" and "policy.hidden_sizes" = "64,64". `prefix` ends with '.' (or is "").
inline void flattenYaml(const YAML::Node& node, const std::string& prefix,
                        std::map<std::string, std::string>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) flattenYaml(kv.second, prefix + kv.first.as<std::string>() + ".", out);
  } else if (node.IsSequence()) {
    std::string joined;
    for (const auto& item : node) joined += (joined.empty() ? "" : ",") + item.as<std::string>();
    out[prefix.substr(0, prefix.size() - 1)] = joined;
  } else {
    out[prefix.substr(0, prefix.size() - 1)] = node.as<std::string>();
  }
}

}  // namespace rcbc::tools
