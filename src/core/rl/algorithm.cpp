#include "rcbc/rl/algorithm.h"

#include <stdexcept>

#include "rcbc/rl/algorithms.h"

namespace rcbc::rl {

Algorithm::Algorithm(const AlgorithmContext& context)
    : context_(context), reporting_estimator_(makeReportingEstimator(context.config.rcbc)) {}

Algorithm::~Algorithm() = default;

void Algorithm::beforeUpdate(const Rollout& rollout, IterationStats& stats) {
  const ConstraintReport report = reporting_estimator_(rollout, stats.alpha);
  stats.threshold = report.threshold;
  stats.constraint = report.constraint;
}

namespace {
template <typename T>
std::unique_ptr<Algorithm> make(const AlgorithmContext& context) {
  return std::make_unique<T>(context);
}
}  // namespace

AlgorithmRegistry::AlgorithmRegistry() {
  add({"ppo", false, make<PpoAlgorithm>});
  add({"ppo_rs", false, make<PpoRsAlgorithm>});
  add({"ppo_gail", true, make<PpoGailAlgorithm>});
  add({"rcbc", true, make<RcbcAlgorithm>});
  add({"constrain2", true, make<Constrain2Algorithm>});
}

AlgorithmRegistry& AlgorithmRegistry::instance() {
  static AlgorithmRegistry registry;
  return registry;
}

void AlgorithmRegistry::add(AlgorithmEntry entry) {
  for (const AlgorithmEntry& e : entries_) {
    if (e.name == entry.name)
      throw std::invalid_argument("algorithm '" + entry.name + "' is registered already");
  }
  if (!entry.make) throw std::invalid_argument("algorithm '" + entry.name + "' has no factory");
  entries_.push_back(std::move(entry));
}

const AlgorithmEntry& AlgorithmRegistry::find(const std::string& name) const {
  std::string list;
  for (const AlgorithmEntry& e : entries_) {
    if (e.name == name) return e;
    list += (list.empty() ? "" : ", ") + e.name;
  }
  throw std::invalid_argument("unknown algorithm '" + name + "' (choose " + list + ")");
}

std::vector<std::string> AlgorithmRegistry::names() const {
  std::vector<std::string> out;
  for (const AlgorithmEntry& e : entries_) out.push_back(e.name);
  return out;
}

bool needsDemonstrations(const std::string& algorithm) {
  return AlgorithmRegistry::instance().find(algorithm).needs_demonstrations;
}

}  // namespace rcbc::rl
