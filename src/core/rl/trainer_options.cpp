#include "rcbc/rl/trainer_options.h"

#include "rcbc/rl/algorithm.h"

#include <cmath>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

namespace rcbc::rl {

namespace {

using Setter = std::function<void(TrainerConfig&, const std::string&)>;

// The caller (setTrainerOption) prefixes the key.
[[noreturn]] void bad(const std::string& /*key*/, const std::string& value, const std::string& why) {
  throw std::invalid_argument("'" + value + "' " + why);
}

double parseDouble(const std::string& key, const std::string& value) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    bad(key, value, "is not a number");
  }
  if (used != value.size()) bad(key, value, "is not a number");
  if (!std::isfinite(v)) bad(key, value, "must be finite");
  return v;
}

long long parseInt(const std::string& key, const std::string& value) {
  const double v = parseDouble(key, value);
  if (v != std::floor(v)) bad(key, value, "must be an integer");
  return static_cast<long long>(v);
}

bool parseBool(const std::string& key, const std::string& value) {
  if (value == "true" || value == "1") return true;
  if (value == "false" || value == "0") return false;
  bad(key, value, "must be true or false");
}

// "1, 2,3" or "[1, 2, 3]" (a YAML list flattened by the front end).
std::vector<double> parseReals(const std::string& key, const std::string& value) {
  std::vector<double> values;
  std::string item;
  std::istringstream in(value);
  while (std::getline(in, item, ',')) {
    const auto first = item.find_first_not_of(" []");
    const auto last = item.find_last_not_of(" []");
    if (first == std::string::npos) continue;
    values.push_back(parseDouble(key, item.substr(first, last - first + 1)));
  }
  return values;
}

std::vector<int> parseSizes(const std::string& key, const std::string& value) {
  std::vector<int> sizes;
  for (double v : parseReals(key, value)) {
    if (v != std::floor(v) || v <= 0 || v > (1 << 20)) bad(key, value, "must list positive layer sizes");
    sizes.push_back(static_cast<int>(v));
  }
  return sizes;
}

// Typed setters with range checks.
template <typename Field>
Setter realField(Field field, double lo, double hi, bool lo_open = false) {
  return [=](TrainerConfig& c, const std::string& v) {
    const double x = parseDouble("", v);
    if (x < lo || x > hi || (lo_open && x == lo)) {
      throw std::invalid_argument("'" + v + "' is outside " + (lo_open ? "(" : "[") + std::to_string(lo) +
                                  ", " + std::to_string(hi) + "]");
    }
    field(c) = x;
  };
}

// A comma-separated list of reals, each in [lo, hi].
template <typename Field>
Setter realsField(Field field, double lo, double hi) {
  return [=](TrainerConfig& c, const std::string& v) {
    auto values = parseReals("", v);
    for (double x : values)
      if (!(x >= lo && x <= hi))
        throw std::invalid_argument("'" + v + "' holds " + std::to_string(x) + ", outside [" +
                                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
    field(c) = std::move(values);
  };
}

template <typename Field>
Setter intField(Field field, long long lo, long long hi) {
  return [=](TrainerConfig& c, const std::string& v) {
    const long long x = parseInt("", v);
    if (x < lo || x > hi) {
      throw std::invalid_argument("'" + v + "' is outside [" + std::to_string(lo) + ", " +
                                  std::to_string(hi) + "]");
    }
    field(c) = static_cast<std::remove_reference_t<decltype(field(c))>>(x);
  };
}

template <typename Field>
Setter boolField(Field field) {
  return [=](TrainerConfig& c, const std::string& v) { field(c) = parseBool("", v); };
}

template <typename Field>
Setter sizesField(Field field) {
  return [=](TrainerConfig& c, const std::string& v) { field(c) = parseSizes("", v); };
}

template <typename Field, typename Parse>
Setter enumField(Field field, Parse parse) {
  return [=](TrainerConfig& c, const std::string& v) { field(c) = parse(v); };
}

void addLagrange(std::map<std::string, Setter>& m, const std::string& prefix,
                 std::function<LagrangeConfig&(TrainerConfig&)> get) {
  constexpr double kBig = 1e12;
  m[prefix + "update"] = enumField([get](TrainerConfig& c) -> MultiplierUpdate& { return get(c).update; },
                                   multiplierUpdateFromString);
  m[prefix + "initial"] = realField([get](TrainerConfig& c) -> double& { return get(c).initial; }, 0, kBig);
  m[prefix + "learning_rate"] =
      realField([get](TrainerConfig& c) -> double& { return get(c).learning_rate; }, 0, kBig);
  m[prefix + "kp"] = realField([get](TrainerConfig& c) -> double& { return get(c).kp; }, 0, kBig);
  m[prefix + "ki"] = realField([get](TrainerConfig& c) -> double& { return get(c).ki; }, 0, kBig);
  m[prefix + "kd"] = realField([get](TrainerConfig& c) -> double& { return get(c).kd; }, 0, kBig);
  m[prefix + "max_value"] =
      realField([get](TrainerConfig& c) -> double& { return get(c).max_value; }, 0, kBig, true);
}

#define RCBC_FIELD(type, expr) [](TrainerConfig& c) -> type& { return c.expr; }

const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> table = [] {
    constexpr double kBig = 1e12;
    constexpr long long kMaxInt = 1LL << 30;
    std::map<std::string, Setter> m;
    m["algorithm"] = [](TrainerConfig& c, const std::string& v) {
      AlgorithmRegistry::instance().find(v);  // "unknown algorithm 'x' (choose ...)"
      c.algorithm = v;
    };
    m["seed"] = [](TrainerConfig& c, const std::string& v) {
      const long long s = parseInt("", v);
      if (s < 0) throw std::invalid_argument("'" + v + "' must be >= 0");
      c.seed = static_cast<std::uint64_t>(s);
    };
    m["policy.hidden_sizes"] = sizesField(RCBC_FIELD(std::vector<int>, policy.hidden_sizes));
    m["policy.activation"] =
        enumField(RCBC_FIELD(nn::Activation, policy.activation), nn::activationFromString);
    m["policy.initial_log_std"] = realField(RCBC_FIELD(double, policy.initial_log_std), -20, 5);
    m["policy.normalize_observations"] = boolField(RCBC_FIELD(bool, policy.normalize_observations));
    m["policy.observation_clip"] = realField(RCBC_FIELD(double, policy.observation_clip), 0, kBig, true);
    m["policy.alpha_conditioned"] = boolField(RCBC_FIELD(bool, policy.alpha_conditioned));
    m["policy.alpha_blend"] = boolField(RCBC_FIELD(bool, policy.alpha_blend));
    m["policy.alpha_blend_correction"] =
        realsField(RCBC_FIELD(std::vector<double>, policy.alpha_blend_correction), 0, kBig);
    m["ppo.learning_rate"] = realField(RCBC_FIELD(double, ppo.learning_rate), 0, 1, true);
    m["ppo.steps_per_iteration"] = intField(RCBC_FIELD(int, ppo.steps_per_iteration), 1, kMaxInt);
    m["ppo.minibatch_size"] = intField(RCBC_FIELD(int, ppo.minibatch_size), 1, kMaxInt);
    m["ppo.epochs"] = intField(RCBC_FIELD(int, ppo.epochs), 1, 1000);
    m["ppo.gamma"] = realField(RCBC_FIELD(double, ppo.gamma), 0, 1);
    m["ppo.gae_lambda"] = realField(RCBC_FIELD(double, ppo.gae_lambda), 0, 1);
    m["ppo.clip_range"] = realField(RCBC_FIELD(double, ppo.clip_range), 0, 10, true);
    m["ppo.value_coef"] = realField(RCBC_FIELD(double, ppo.value_coef), 0, kBig);
    m["ppo.entropy_coef"] = realField(RCBC_FIELD(double, ppo.entropy_coef), 0, kBig);
    m["ppo.max_grad_norm"] = realField(RCBC_FIELD(double, ppo.max_grad_norm), 0, kBig, true);
    m["ppo.normalize_advantages"] = boolField(RCBC_FIELD(bool, ppo.normalize_advantages));
    m["ppo.normalize_rewards"] = boolField(RCBC_FIELD(bool, ppo.normalize_rewards));
    m["ppo.max_episode_steps"] = intField(RCBC_FIELD(int, ppo.max_episode_steps), 0, kMaxInt);
    m["ppo.action_smoothness"] = realField(RCBC_FIELD(double, ppo.action_smoothness), 0, kBig);
    m["ppo.action_smoothness_order"] = intField(RCBC_FIELD(int, ppo.action_smoothness_order), 1, 2);
    m["ppo.spatial_smoothness"] = realField(RCBC_FIELD(double, ppo.spatial_smoothness), 0, kBig);
    m["ppo.spatial_noise"] = realField(RCBC_FIELD(double, ppo.spatial_noise), 0, kBig, true);
    m["ppo.smoothness_weights"] =
        realsField(RCBC_FIELD(std::vector<double>, ppo.smoothness_weights), 0, kBig);
    m["rcbc.alpha"] = realField(RCBC_FIELD(double, rcbc.alpha), 0, 10);
    m["rcbc.r_max"] = realField(RCBC_FIELD(double, rcbc.r_max), -kBig, kBig);
    m["rcbc.r_base"] = realField(RCBC_FIELD(double, rcbc.r_base), -kBig, kBig);
    m["rcbc.estimate"] =
        enumField(RCBC_FIELD(ConstraintEstimate, rcbc.estimate), constraintEstimateFromString);
    m["rcbc.estimate_episodes"] = intField(RCBC_FIELD(int, rcbc.estimate_episodes), 1, 1000);
    m["rcbc.estimate_every"] = intField(RCBC_FIELD(int, rcbc.estimate_every), 1, kMaxInt);
    m["rcbc.multiplier"] = enumField(RCBC_FIELD(MultiplierKind, rcbc.multiplier), multiplierKindFromString);
    m["rcbc.normalization"] =
        enumField(RCBC_FIELD(ConstraintNormalization, rcbc.normalization), constraintNormalizationFromString);
    m["rcbc.bc_minibatch_size"] = intField(RCBC_FIELD(int, rcbc.bc_minibatch_size), 1, kMaxInt);
    m["rcbc.bc_trim"] = realField(RCBC_FIELD(double, rcbc.bc_trim), 0, 1e3);
    m["rcbc.bc_min_std"] = realField(RCBC_FIELD(double, rcbc.bc_min_std), 0, 1e3);
    m["rcbc.demo_smoothness"] = realField(RCBC_FIELD(double, rcbc.demo_smoothness), 0, kBig);
    m["rcbc.bc_label_smoothing"] = realField(RCBC_FIELD(double, rcbc.bc_label_smoothing), 0, 1);
    m["rcbc.multiplier_hidden"] = sizesField(RCBC_FIELD(std::vector<int>, rcbc.multiplier_hidden));
    m["rcbc.multiplier_learning_rate"] =
        realField(RCBC_FIELD(double, rcbc.multiplier_learning_rate), 0, 1, true);
    m["rcbc.multiplier_epochs"] = intField(RCBC_FIELD(int, rcbc.multiplier_epochs), 1, 1000);
    m["rcbc.alpha_uniform"] = boolField(RCBC_FIELD(bool, rcbc.alpha_uniform));
    m["rcbc.alpha_samples"] = realsField(RCBC_FIELD(std::vector<double>, rcbc.alpha_samples), 0, 10);
    m["rcbc.smoothness_scale_at_alpha_1"] =
        realField(RCBC_FIELD(double, rcbc.smoothness_scale_at_alpha_1), 0, kBig);
    m["rcbc.smoothness_scale_geometric"] = boolField(RCBC_FIELD(bool, rcbc.smoothness_scale_geometric));
    m["rcbc.correction_checkpoint"] = [](TrainerConfig& c, const std::string& v) {
      c.rcbc.correction_checkpoint = v;
    };
    addLagrange(m, "rcbc.lagrange.", [](TrainerConfig& c) -> LagrangeConfig& { return c.rcbc.lagrange; });
    m["gail.beta"] = realField(RCBC_FIELD(double, gail.beta), 0, kBig);
    m["gail.hidden_sizes"] = sizesField(RCBC_FIELD(std::vector<int>, gail.hidden_sizes));
    m["gail.learning_rate"] = realField(RCBC_FIELD(double, gail.learning_rate), 0, 1, true);
    m["gail.epochs"] = intField(RCBC_FIELD(int, gail.epochs), 1, 1000);
    m["gail.minibatch_size"] = intField(RCBC_FIELD(int, gail.minibatch_size), 1, kMaxInt);
    // Negative allowed: a Gaussian policy's NLL is negative once its std is small (it is not a KL >= 0).
    m["constrain2.epsilon"] = realField(RCBC_FIELD(double, constrain2.epsilon), -kBig, kBig);
    m["constrain2.bc_minibatch_size"] = intField(RCBC_FIELD(int, constrain2.bc_minibatch_size), 1, kMaxInt);
    addLagrange(m, "constrain2.multiplier.",
                [](TrainerConfig& c) -> LagrangeConfig& { return c.constrain2.multiplier; });
    return m;
  }();
  return table;
}

#undef RCBC_FIELD

}  // namespace

void setTrainerOption(TrainerConfig& config, const std::string& key, const std::string& value) {
  const auto& table = setters();
  const auto it = table.find(key);
  if (it == table.end()) {
    std::string known;
    for (const auto& [name, setter] : table) known += (known.empty() ? "" : ", ") + name;
    throw std::invalid_argument("unknown trainer option '" + key + "' (known: " + known + ")");
  }
  try {
    it->second(config, value);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("trainer option '" + key + "': " + e.what());
  }
}

const std::vector<std::string>& trainerOptionNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, setter] : setters()) n.push_back(name);
    return n;
  }();
  return names;
}

}  // namespace rcbc::rl
