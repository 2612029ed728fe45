#include "rcbc/rl/trainer_config.h"

#include <stdexcept>
#include <utility>
#include <vector>

namespace rcbc::rl {

namespace {

// One table per enum: the names it parses and prints.
template <typename E>
using Names = std::vector<std::pair<const char*, E>>;

const Names<ConstraintEstimate> kEstimates{
    {"episode_return", ConstraintEstimate::EpisodeReturn},
    {"critic_q", ConstraintEstimate::CriticQ},
    {"discounted_episode_return", ConstraintEstimate::DiscountedEpisodeReturn},
    {"deterministic_return", ConstraintEstimate::DeterministicReturn}};
const Names<MultiplierKind> kMultiplierKinds{{"global", MultiplierKind::Global},
                                             {"tabular", MultiplierKind::Tabular},
                                             {"network", MultiplierKind::Network}};
const Names<ConstraintNormalization> kNormalizations{{"none", ConstraintNormalization::None},
                                                     {"threshold", ConstraintNormalization::Threshold},
                                                     {"r_max", ConstraintNormalization::RMax}};

template <typename E>
E parse(const std::string& name, const Names<E>& names, const char* what) {
  std::string list;
  for (const auto& [n, e] : names) {
    if (name == n) return e;
    list += (list.empty() ? "" : ", ") + std::string(n);
  }
  throw std::invalid_argument(std::string("unknown ") + what + " '" + name + "' (choose " + list + ")");
}

template <typename E>
std::string print(E value, const Names<E>& names) {
  for (const auto& [n, e] : names) {
    if (e == value) return n;
  }
  return names.front().first;
}

}  // namespace

ConstraintEstimate constraintEstimateFromString(const std::string& name) {
  return parse(name, kEstimates, "constraint estimate");
}
std::string toString(ConstraintEstimate e) { return print(e, kEstimates); }
MultiplierKind multiplierKindFromString(const std::string& name) {
  return parse(name, kMultiplierKinds, "multiplier kind");
}
std::string toString(MultiplierKind k) { return print(k, kMultiplierKinds); }
ConstraintNormalization constraintNormalizationFromString(const std::string& name) {
  return parse(name, kNormalizations, "constraint normalization");
}
std::string toString(ConstraintNormalization n) { return print(n, kNormalizations); }

}  // namespace rcbc::rl
