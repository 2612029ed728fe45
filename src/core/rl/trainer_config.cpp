#include "rcbc/rl/trainer_config.h"

#include <stdexcept>

namespace rcbc::rl {

namespace {

template <typename E>
E parseEnum(const std::string& name, std::initializer_list<std::pair<const char*, E>> choices,
            const char* what) {
  std::string list;
  for (const auto& [n, e] : choices) {
    if (name == n) return e;
    list += (list.empty() ? "" : ", ") + std::string(n);
  }
  throw std::invalid_argument(std::string("unknown ") + what + " '" + name + "' (choose " + list + ")");
}

}  // namespace

ConstraintEstimate constraintEstimateFromString(const std::string& name) {
  return parseEnum<ConstraintEstimate>(
      name,
      {{"episode_return", ConstraintEstimate::EpisodeReturn},
       {"critic_q", ConstraintEstimate::CriticQ},
       {"discounted_episode_return", ConstraintEstimate::DiscountedEpisodeReturn},
       {"deterministic_return", ConstraintEstimate::DeterministicReturn}},
      "constraint estimate");
}
std::string toString(ConstraintEstimate e) {
  if (e == ConstraintEstimate::DiscountedEpisodeReturn) return "discounted_episode_return";
  if (e == ConstraintEstimate::DeterministicReturn) return "deterministic_return";
  return e == ConstraintEstimate::CriticQ ? "critic_q" : "episode_return";
}
MultiplierKind multiplierKindFromString(const std::string& name) {
  return parseEnum<MultiplierKind>(name,
                                   {{"global", MultiplierKind::Global},
                                    {"tabular", MultiplierKind::Tabular},
                                    {"network", MultiplierKind::Network}},
                                   "multiplier kind");
}
std::string toString(MultiplierKind k) {
  return k == MultiplierKind::Tabular ? "tabular" : (k == MultiplierKind::Network ? "network" : "global");
}
ConstraintNormalization constraintNormalizationFromString(const std::string& name) {
  return parseEnum<ConstraintNormalization>(name,
                                            {{"none", ConstraintNormalization::None},
                                             {"threshold", ConstraintNormalization::Threshold},
                                             {"r_max", ConstraintNormalization::RMax}},
                                            "constraint normalization");
}
std::string toString(ConstraintNormalization n) {
  return n == ConstraintNormalization::None
             ? "none"
             : (n == ConstraintNormalization::Threshold ? "threshold" : "r_max");
}

}  // namespace rcbc::rl
