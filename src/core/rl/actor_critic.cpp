#include "rcbc/rl/actor_critic.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rcbc::rl {

namespace {

std::string joinSizes(const std::vector<int>& sizes) {
  std::string s;
  for (std::size_t i = 0; i < sizes.size(); ++i) s += (i ? "," : "") + std::to_string(sizes[i]);
  return s;
}

std::vector<int> parseSizes(const std::string& text, const std::string& where) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      out.push_back(std::stoi(item));
    } catch (const std::exception&) {
      throw std::runtime_error("bad hidden_sizes '" + text + "'" + where);
    }
  }
  return out;
}

}  // namespace

template <typename Scalar>
ActorCritic<Scalar>::ActorCritic(const envs::Space& observation_space, const envs::Space& action_space,
                                 const ActorCriticConfig& config, Rng& rng)
    : observation_space_(observation_space), action_space_(action_space), config_(config) {
  if (observation_space.kind != envs::Space::Kind::Box || observation_space.size <= 0) {
    throw std::invalid_argument("ActorCritic: the observation space must be a non-empty Box");
  }
  if (action_space.size <= 0) throw std::invalid_argument("ActorCritic: the action space is empty");
  if (action_space.kind == envs::Space::Kind::Box &&
      (action_space.low.size() != action_space.size || action_space.high.size() != action_space.size)) {
    throw std::invalid_argument("ActorCritic: Box action space bounds do not match its size");
  }
  std::vector<int> actor_sizes{inputSize()};
  actor_sizes.insert(actor_sizes.end(), config.hidden_sizes.begin(), config.hidden_sizes.end());
  std::vector<int> critic_sizes = actor_sizes;
  actor_sizes.push_back(action_space.size);  // mean (Box) or logits (Discrete)
  critic_sizes.push_back(1);
  if (config.alpha_blend && !config.alpha_conditioned)
    throw std::invalid_argument("ActorCritic: alpha_blend needs alpha_conditioned (alpha mixes the heads)");
  if (!config.alpha_blend_correction.empty() && !config.alpha_blend)
    throw std::invalid_argument(
        "ActorCritic: alpha_blend_correction needs alpha_blend (it corrects the mix)");
  try {  // ActorNetwork checks the scales; the message names the option
    actor_ = ActorNetwork<Scalar>(actor_sizes, config.activation, config.alpha_blend,
                                  config.alpha_blend_correction);
  } catch (const std::invalid_argument& e) {
    if (config.alpha_blend_correction.empty()) throw;
    throw std::invalid_argument(
        std::string("ActorCritic: alpha_blend_correction (1 to correct an output, 0 to "
                    "keep its mix): ") +
        e.what());
  }
  critic_ = nn::Mlp<Scalar>(critic_sizes, config.activation);
  const int log_std_size = discrete() ? 0 : action_space.size;
  critic_offset_ = actor_.numParameters() + log_std_size;
  parameters_.resize(critic_offset_ + critic_.numParameters());
  // SB3/CleanRL PPO initialisation: orthogonal, gain sqrt(2) hidden, 0.01 policy output, 1 value output.
  actor_.initialize(parameters_.data(), rng, std::sqrt(2.0), 0.01);
  parameters_.segment(actor_.numParameters(), log_std_size)
      .setConstant(static_cast<Scalar>(config.initial_log_std));
  critic_.initialize(parameters_.data() + critic_offset_, rng, std::sqrt(2.0), 1.0);
  normalizer_ = nn::RunningNormalizer(observation_space.size, config.observation_clip);
}

template <typename Scalar>
Eigen::Map<const typename ActorCritic<Scalar>::Vec> ActorCritic<Scalar>::logStd() const {
  return Eigen::Map<const Vec>(parameters_.data() + actor_.numParameters(),
                               discrete() ? 0 : action_space_.size);
}

template <typename Scalar>
void ActorCritic<Scalar>::makeInputs(const Eigen::Ref<const Eigen::MatrixXd>& observations,
                                     Mat& inputs) const {
  makeInputs(observations, alpha_, inputs);
}

template <typename Scalar>
void ActorCritic<Scalar>::makeInputs(const Eigen::Ref<const Eigen::MatrixXd>& observations, double alpha,
                                     Mat& inputs) const {
  if (observations.rows() != observationSize()) {
    throw std::invalid_argument("ActorCritic: observation has " + std::to_string(observations.rows()) +
                                " values, the policy expects " + std::to_string(observationSize()));
  }
  inputs.resize(inputSize(), observations.cols());
  if (config_.normalize_observations) {
    normalizer_.normalize(observations, inputs.topRows(observationSize()));
  } else {
    inputs.topRows(observationSize()) = observations.template cast<Scalar>();
  }
  if (config_.alpha_conditioned) inputs.row(observationSize()).setConstant(static_cast<Scalar>(alpha));
}

template <typename Scalar>
void ActorCritic<Scalar>::act(const Eigen::Ref<const Mat>& input, Rng& rng, bool deterministic,
                              Eigen::VectorXd& env_action, Eigen::Ref<Vec> raw_action, double& log_prob,
                              double& value) const {
  const Mat& out = actor_.forward(parameters_.data(), input, actor_cache_);
  row_a_.resize(1);
  if (discrete()) {
    const int a = deterministic ? nn::Categorical<Scalar>::mode(out.col(0))
                                : nn::Categorical<Scalar>::sample(out.col(0), rng);
    raw_action[0] = static_cast<Scalar>(a);
    row_b_.resize(1);
    row_b_[0] = static_cast<Scalar>(a);
    nn::Categorical<Scalar>::logProb(out, row_b_, row_a_);
    env_action.resize(1);
    env_action[0] = a;
  } else {
    if (deterministic) {
      raw_action = out.col(0);
    } else {
      nn::DiagGaussian<Scalar>::sample(out.col(0), logStd(), rng, raw_action);
    }
    nn::DiagGaussian<Scalar>::logProb(out, logStd(), raw_action, row_a_);
    env_action.resize(action_space_.size);
    for (int i = 0; i < action_space_.size; ++i) {
      env_action[i] =
          std::min(std::max(static_cast<double>(raw_action[i]), action_space_.low[i]), action_space_.high[i]);
    }
  }
  log_prob = static_cast<double>(row_a_[0]);
  value =
      static_cast<double>(critic_.forward(parameters_.data() + critic_offset_, input, critic_cache_)(0, 0));
}

template <typename Scalar>
Eigen::VectorXd ActorCritic<Scalar>::actDeterministic(const Eigen::VectorXd& observation) const {
  makeInputs(observation, scratch_input_);
  raw_scratch_.resize(actionSize());
  Eigen::VectorXd action;
  double lp = 0, v = 0;
  Rng unused(0);
  act(scratch_input_, unused, true, action, raw_scratch_, lp, v);
  return action;
}

template <typename Scalar>
void ActorCritic<Scalar>::values(const Eigen::Ref<const Mat>& inputs, Row& out) const {
  out = critic_.forward(parameters_.data() + critic_offset_, inputs, critic_cache_).row(0);
}

template <typename Scalar>
double ActorCritic<Scalar>::value(const Eigen::Ref<const Mat>& input) const {
  return static_cast<double>(
      critic_.forward(parameters_.data() + critic_offset_, input, critic_cache_)(0, 0));
}

template <typename Scalar>
void ActorCritic<Scalar>::logProbs(const Eigen::Ref<const Mat>& inputs, const Eigen::Ref<const Mat>& actions,
                                   Row& out) const {
  actorLogProbs(inputs, actions, logStd(), actor_cache_, out);
}

template <typename Scalar>
const typename ActorCritic<Scalar>::Mat& ActorCritic<Scalar>::actorLogProbs(
    const Eigen::Ref<const Mat>& inputs, const Eigen::Ref<const Mat>& actions,
    const Eigen::Ref<const Vec>& log_std, ActorCache<Scalar>& cache, Row& log_probs) const {
  const Mat& out = actor_.forward(parameters_.data(), inputs, cache);
  log_probs.resize(inputs.cols());
  if (discrete()) {
    nn::Categorical<Scalar>::logProb(out, actions.row(0), log_probs);
  } else {
    nn::DiagGaussian<Scalar>::logProb(out, log_std, actions, log_probs);
  }
  return out;
}

template <typename Scalar>
LossReport ActorCritic<Scalar>::lossAndGradient(const PpoBatch<Scalar>* ppo, const BcBatch<Scalar>* bc,
                                                const LossCoefficients& coefficients, Vec& grad,
                                                const SmoothnessBatch<Scalar>* smoothness) const {
  grad.setZero(numParameters());
  LossReport report;
  double total = 0.0;  // accumulated term by term, in this order
  if (ppo != nullptr && ppo->size() > 0) {
    addPolicyTerms(*ppo, coefficients, grad, report, total);
    addValueTerm(*ppo, coefficients, grad, report, total);
  }
  if (bc != nullptr && bc->size() > 0) addBcTerm(*bc, grad, report, total);
  if (smoothness != nullptr && smoothness->size() > 0) addSmoothnessTerm(*smoothness, grad, report, total);
  report.total = total;
  return report;
}

// Clipped surrogate (weighted per pair) and entropy bonus: gradients of the actor and log-std.
template <typename Scalar>
void ActorCritic<Scalar>::addPolicyTerms(const PpoBatch<Scalar>& batch, const LossCoefficients& coefficients,
                                         Vec& grad, LossReport& report, double& total) const {
  const PpoBatch<Scalar>* ppo = &batch;
  Eigen::Map<Vec> g_log_std(grad.data() + actor_.numParameters(), discrete() ? 0 : action_space_.size);
  const auto log_std = logStd();
  const int n = ppo->size();
  const bool weighted = ppo->actor_weights.size() == n;
  Row& logp = row_a_;
  const Mat& out = actorLogProbs(ppo->inputs, ppo->actions, log_std, actor_cache_, logp);
  Row& d_logp = row_b_;
  d_logp.resize(n);
  const double eps = coefficients.clip_range;
  double policy_loss = 0.0, weighted_loss = 0.0, kl = 0.0, clipped = 0.0;
  for (int j = 0; j < n; ++j) {
    const double log_ratio = static_cast<double>(logp[j]) - static_cast<double>(ppo->old_log_probs[j]);
    const double r = std::exp(log_ratio);
    const double a = ppo->advantages[j];
    const double s1 = r * a;
    const double s2 = std::min(std::max(r, 1.0 - eps), 1.0 + eps) * a;
    const double w = weighted ? static_cast<double>(ppo->actor_weights[j]) : 1.0;
    const double loss = -std::min(s1, s2);
    policy_loss += loss;
    weighted_loss += w * loss;
    // d(-min(s1, s2))/dlogp: -r A where the unclipped term is the minimum, 0 where clipping binds.
    d_logp[j] = static_cast<Scalar>(s1 <= s2 ? -w * r * a / n : 0.0);
    kl += (r - 1.0) - log_ratio;
    clipped += std::abs(r - 1.0) > eps ? 1.0 : 0.0;
  }
  report.policy_loss = policy_loss / n;
  report.approx_kl = kl / n;
  report.clip_fraction = clipped / n;
  total += weighted_loss / n;

  if (discrete()) {
    Row& ent = row_c_;
    ent.resize(n);
    nn::Categorical<Scalar>::entropy(out, ent);
    report.entropy = static_cast<double>(ent.sum()) / n;
    total -= coefficients.entropy_coef * report.entropy;
    Row& d_ent = row_d_;
    d_ent.setConstant(n, static_cast<Scalar>(-coefficients.entropy_coef / n));
    nn::Categorical<Scalar>::gradient(out, ppo->actions.row(0), d_logp, d_ent, d_out_);
  } else {
    report.entropy = static_cast<double>(nn::DiagGaussian<Scalar>::entropy(log_std));
    total -= coefficients.entropy_coef * report.entropy;
    nn::DiagGaussian<Scalar>::logProbGradient(out, log_std, ppo->actions, d_logp, d_out_, g_log_std);
    g_log_std.array() -= static_cast<Scalar>(coefficients.entropy_coef);
  }
  actor_.backward(parameters_.data(), actor_cache_, d_out_, grad.data());
}

// Value loss: the critic's gradient.
template <typename Scalar>
void ActorCritic<Scalar>::addValueTerm(const PpoBatch<Scalar>& batch, const LossCoefficients& coefficients,
                                       Vec& grad, LossReport& report, double& total) const {
  const PpoBatch<Scalar>* ppo = &batch;
  const int n = ppo->size();
  const Scalar* params = parameters_.data();
  const Mat& v = critic_.forward(params + critic_offset_, ppo->inputs, critic_cache_);
  d_value_.resize(1, n);
  double value_loss = 0.0;
  for (int j = 0; j < n; ++j) {
    const double diff = static_cast<double>(v(0, j)) - static_cast<double>(ppo->returns[j]);
    value_loss += diff * diff;
    d_value_(0, j) = static_cast<Scalar>(2.0 * coefficients.value_coef * diff / n);
  }
  report.value_loss = value_loss / n;
  total += coefficients.value_coef * report.value_loss;
  critic_.backward(params + critic_offset_, critic_cache_, d_value_, grad.data() + critic_offset_);
}

// BC NLL (weighted, optionally trimmed, log-std floored): gradients of the actor and log-std.
template <typename Scalar>
void ActorCritic<Scalar>::addBcTerm(const BcBatch<Scalar>& batch, Vec& grad, LossReport& report,
                                    double& total) const {
  const BcBatch<Scalar>* bc = &batch;
  Eigen::Map<Vec> g_log_std(grad.data() + actor_.numParameters(), discrete() ? 0 : action_space_.size);
  const auto log_std = logStd();
  const int pairs = bc->size();
  const bool weighted = bc->weights.size() == pairs;
  const Vec bc_log_std = log_std.array().max(static_cast<Scalar>(bc->min_log_std));
  Row& logp = row_a_;
  const Mat& out = actorLogProbs(bc->inputs, bc->actions, bc_log_std, bc_cache_, logp);
  Row& d_logp = row_b_;
  d_logp.resize(pairs);
  double nll = 0.0, weighted_nll = 0.0;
  int trimmed = 0;
  const bool trimming = bc->trim > 0.0 && !discrete();
  // The trim distance in action units, per dimension: trim standard deviations.
  const Eigen::ArrayXd trim_distance =
      trimming ? Eigen::ArrayXd(bc->trim * bc_log_std.template cast<double>().array().exp())
               : Eigen::ArrayXd();
  for (int j = 0; j < pairs; ++j) {
    double w = weighted ? static_cast<double>(bc->weights[j]) : 1.0;
    if (trimming) {
      for (Eigen::Index i = 0; i < out.rows(); ++i) {
        if (std::abs(static_cast<double>(bc->actions(i, j) - out(i, j))) > trim_distance[i]) {
          w = 0.0;
          ++trimmed;
          break;
        }
      }
    }
    nll -= logp[j];
    weighted_nll -= w * logp[j];
    d_logp[j] = static_cast<Scalar>(-w / pairs);
  }
  report.bc_nll = nll / pairs;
  report.bc_trimmed = static_cast<double>(trimmed) / pairs;
  total += weighted_nll / pairs;
  if (discrete()) {
    row_d_.setZero(pairs);
    nn::Categorical<Scalar>::gradient(out, bc->actions.row(0), d_logp, row_d_, d_bc_out_);
  } else {
    Vec g_bc_log_std = Vec::Zero(log_std.size());
    nn::DiagGaussian<Scalar>::logProbGradient(out, bc_log_std, bc->actions, d_logp, d_bc_out_, g_bc_log_std);
    for (Eigen::Index i = 0; i < log_std.size(); ++i) {
      if (log_std[i] > static_cast<Scalar>(bc->min_log_std)) {  // no pull below the floor
        g_log_std[i] += g_bc_log_std[i];
      }
    }
  }
  actor_.backward(parameters_.data(), bc_cache_, d_bc_out_, grad.data());
}

// Temporal smoothness: the difference D = sum_k c_k out(s_t+k) (c = 1, -1 or 1, -2, 1), and
// d|D_i|/d out_i(s_t+k) = c_k sign(D_i), scaled by coef / P.
template <typename Scalar>
void ActorCritic<Scalar>::addSmoothnessTerm(const SmoothnessBatch<Scalar>& batch, Vec& grad,
                                            LossReport& report, double& total) const {
  if (batch.order != 1 && batch.order != 2)
    throw std::invalid_argument("SmoothnessBatch: order must be 1 or 2, not " + std::to_string(batch.order));
  static constexpr double kCoefficients[2][3] = {{1.0, -1.0, 0.0}, {1.0, -2.0, 1.0}};
  const double* c = kCoefficients[batch.order - 1];
  const int pairs = batch.size();
  for (int k = 0; k <= batch.order; ++k) {
    const Mat& out = actor_.forward(parameters_.data(), batch.steps[k], smooth_caches_[k]);
    if (k == 0)
      d_smooth_ = out;
    else
      d_smooth_ += static_cast<Scalar>(c[k]) * out;
  }
  const bool weighted = batch.weights.size() > 0;
  if (weighted && batch.weights.size() != d_smooth_.rows())
    throw std::invalid_argument("SmoothnessBatch: " + std::to_string(batch.weights.size()) +
                                " weights for an actor with " + std::to_string(d_smooth_.rows()) +
                                " outputs");
  const bool run_weighted = batch.run_weights.size() > 0;
  if (run_weighted && batch.run_weights.size() != pairs)
    throw std::invalid_argument("SmoothnessBatch: " + std::to_string(batch.run_weights.size()) +
                                " run weights for " + std::to_string(pairs) + " runs");
  // d_smooth_ becomes coef / P * r_j * w_i * sign(D_ij), the loss coef / P * sum r_j w_i |D_ij|.
  const auto weigh = [&] {
    if (weighted) d_smooth_ = batch.weights.asDiagonal() * d_smooth_;
    if (run_weighted) d_smooth_ = d_smooth_ * batch.run_weights.asDiagonal();
  };
  weigh();
  report.action_change = static_cast<double>(d_smooth_.cwiseAbs().sum()) / pairs;
  total += batch.coef * report.action_change;
  const auto step = static_cast<Scalar>(batch.coef / pairs);
  d_smooth_ = d_smooth_.unaryExpr([step](Scalar d) { return d > 0 ? step : (d < 0 ? -step : Scalar(0)); });
  weigh();
  for (int k = 0; k <= batch.order; ++k) {
    d_out_ = static_cast<Scalar>(c[k]) * d_smooth_;
    actor_.backward(parameters_.data(), smooth_caches_[k], d_out_, grad.data());
  }
}

template <typename Scalar>
double ActorCritic<Scalar>::addSmoothnessGradient(const SmoothnessBatch<Scalar>& batch, Vec& grad) const {
  LossReport report;
  double total = 0.0;
  if (batch.size() > 0) addSmoothnessTerm(batch, grad, report, total);
  return total;
}

template <typename Scalar>
void ActorCritic<Scalar>::save(nn::Checkpoint& cp, const std::string& prefix) const {
  cp.addTensor(prefix + "parameters", parameters_);
  normalizer_.save(cp, prefix + "normalizer/");
  cp.setMeta(prefix + "observation_size", std::to_string(observationSize()));
  cp.setMeta(prefix + "action_kind", discrete() ? "discrete" : "box");
  cp.setMeta(prefix + "action_size", std::to_string(action_space_.size));
  if (!discrete()) {
    cp.addTensor(prefix + "action_low", action_space_.low);
    cp.addTensor(prefix + "action_high", action_space_.high);
  }
  cp.setMeta(prefix + "hidden_sizes", joinSizes(config_.hidden_sizes));
  cp.setMeta(prefix + "activation", nn::toString(config_.activation));
  cp.setMeta(prefix + "normalize_observations", config_.normalize_observations ? "true" : "false");
  cp.setMeta(prefix + "alpha_conditioned", config_.alpha_conditioned ? "true" : "false");
  if (config_.alpha_blend) cp.setMeta(prefix + "alpha_blend", "true");  // absent: one head
  if (actor_.corrected()) {
    const std::vector<double>& m = config_.alpha_blend_correction;
    cp.addTensor(prefix + "alpha_blend_correction",
                 Eigen::Map<const Eigen::VectorXd>(m.data(), static_cast<Eigen::Index>(m.size())));
  }
  cp.setMeta(prefix + "alpha", alpha_);
}

template <typename Scalar>
ActorCritic<Scalar> ActorCritic<Scalar>::load(const nn::Checkpoint& cp, const std::string& prefix) {
  const std::string where = " in checkpoint '" + cp.path() + "'";
  // Sizes are checked before anything is allocated: a corrupt (or hostile) file with a valid
  // CRC must not make the loader allocate gigabytes or cast an out-of-range double.
  auto count = [&](const std::string& key, double max) {
    const double v = cp.metaDouble(prefix + key);
    if (!(v >= 1 && v <= max) || v != std::floor(v))
      throw std::runtime_error("metadata '" + prefix + key + "' = " + cp.meta(prefix + key) +
                               " is not a count in [1, " + std::to_string(static_cast<long>(max)) + "]" +
                               where);
    return static_cast<int>(v);
  };
  const int obs_size = count("observation_size", 1e6);
  const int act_size = count("action_size", 1e6);
  const std::string kind = cp.meta(prefix + "action_kind");
  envs::Space obs = envs::Space::box(Eigen::VectorXd::Constant(obs_size, -INFINITY),
                                     Eigen::VectorXd::Constant(obs_size, INFINITY));
  envs::Space act;
  if (kind == "discrete") {
    act = envs::Space::discrete(act_size);
  } else if (kind == "box") {
    act = envs::Space::box(cp.tensor(prefix + "action_low", act_size, 1).matrix(),
                           cp.tensor(prefix + "action_high", act_size, 1).matrix());
  } else {
    throw std::runtime_error("unknown action_kind '" + kind + "'" + where);
  }
  ActorCriticConfig config;
  config.hidden_sizes = parseSizes(cp.meta(prefix + "hidden_sizes"), where);
  try {
    config.activation = nn::activationFromString(cp.meta(prefix + "activation"));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what() + where);
  }
  config.normalize_observations = cp.meta(prefix + "normalize_observations") == "true";
  config.alpha_conditioned = cp.meta(prefix + "alpha_conditioned") == "true";
  config.alpha_blend = cp.hasMeta(prefix + "alpha_blend") && cp.meta(prefix + "alpha_blend") == "true";
  if (config.alpha_blend && !config.alpha_conditioned)
    throw std::runtime_error("metadata '" + prefix + "alpha_blend' without alpha_conditioned" + where);
  if (cp.hasTensor(prefix + "alpha_blend_correction")) {
    const Eigen::VectorXd m = cp.tensor(prefix + "alpha_blend_correction", act_size, 1).matrix();
    config.alpha_blend_correction.assign(m.data(), m.data() + m.size());
    if (!config.alpha_blend)
      throw std::runtime_error("tensor '" + prefix + "alpha_blend_correction' without alpha_blend" + where);
  }
  // The actor's weights alone must fit the stored parameter vector (bounded by the file size).
  const nn::Tensor& stored = cp.tensor(prefix + "parameters");
  double weights = 0.0;
  double in = obs_size + (config.alpha_conditioned && !config.alpha_blend ? 1 : 0);
  for (int h : config.hidden_sizes) {
    if (h < 1 || h > 1000000)
      throw std::runtime_error("bad hidden_sizes '" + cp.meta(prefix + "hidden_sizes") + "'" + where);
    weights += in * h;
    in = h;
  }
  weights += in * act_size;
  if (config.alpha_blend) weights *= config.alpha_blend_correction.empty() ? 2 : 3;  // (a lower bound)
  if (weights > static_cast<double>(stored.data.size()))
    throw std::runtime_error("observation_size, action_size and hidden_sizes need over " +
                             std::to_string(static_cast<long long>(weights)) + " parameters, tensor '" +
                             prefix + "parameters' holds " + std::to_string(stored.data.size()) + where);
  Rng rng(0);
  ActorCritic out;
  try {
    out = ActorCritic(obs, act, config, rng);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what() + where);
  }
  const nn::Tensor& p = cp.tensor(prefix + "parameters", out.numParameters(), 1);
  out.parameters_ = p.matrix().template cast<Scalar>();
  out.normalizer_ = nn::RunningNormalizer::load(cp, prefix + "normalizer/");
  if (out.normalizer_.size() != obs_size) {
    throw std::runtime_error("normaliser size " + std::to_string(out.normalizer_.size()) +
                             " != observation size " + std::to_string(obs_size) + where);
  }
  out.config_.observation_clip = out.normalizer_.clip();
  out.alpha_ = cp.metaDouble(prefix + "alpha");
  return out;
}

template <typename Scalar>
void ActorCritic<Scalar>::copyNetworkFrom(const ActorCritic& source) {
  auto refuse = [](const std::string& what) {
    throw std::invalid_argument("ActorCritic::copyNetworkFrom: the source network has another " + what);
  };
  if (!source.action_space_.sameAs(action_space_)) refuse("action space");
  if (source.observationSize() != observationSize()) refuse("observation size");
  if (source.config_.hidden_sizes != config_.hidden_sizes) refuse("hidden_sizes");
  if (source.config_.activation != config_.activation) refuse("activation");
  if (source.config_.alpha_conditioned && !config_.alpha_conditioned) refuse("input (it takes alpha)");
  if (source.config_.alpha_blend && !config_.alpha_blend) refuse("actor (two heads mixed by alpha)");
  if (source.actor_.corrected() && source.actor_.correctionScale() != actor_.correctionScale())
    refuse("actor (a corrected blend with other output scales)");
  if (config_.alpha_blend && source.config_.alpha_conditioned && !source.config_.alpha_blend)
    refuse("actor (one head that takes alpha; each head here takes the observation alone)");
  const int hidden = config_.hidden_sizes.empty() ? actor_.outputSize() : config_.hidden_sizes.front();
  // W_0 is hidden x input, column-major: the alpha input is one more column after the observation's.
  auto copyMlp = [&](const nn::Mlp<Scalar>& from, int from_offset, const nn::Mlp<Scalar>& to, int to_offset) {
    const int first = observationSize() * hidden;
    parameters_.segment(to_offset, first) = source.parameters_.segment(from_offset, first);
    if (to.inputSize() > observationSize()) {  // the alpha column: the source's, or zero weights
      if (from.inputSize() > observationSize())
        parameters_.segment(to_offset + first, hidden) =
            source.parameters_.segment(from_offset + first, hidden);
      else
        parameters_.segment(to_offset + first, hidden).setZero();
    }
    const int rest = from.numParameters() - from.inputSize() * hidden;
    parameters_.segment(to_offset + to.inputSize() * hidden, rest) =
        source.parameters_.segment(from_offset + from.inputSize() * hidden, rest);
  };
  for (int h = 0; h < actor_.numHeads(); ++h) {
    const int from_head = source.actor_.blended() ? h : 0;
    copyMlp(source.actor_.head(), source.actor_.headOffset(from_head), actor_.head(), actor_.headOffset(h));
  }
  if (source.actor_.corrected())
    copyMlp(source.actor_.correction(), source.actor_.correctionOffset(), actor_.correction(),
            actor_.correctionOffset());
  const int log_std_size = critic_offset_ - actor_.numParameters();
  parameters_.segment(actor_.numParameters(), log_std_size) =
      source.parameters_.segment(source.actor_.numParameters(), log_std_size);
  copyMlp(source.critic_, source.critic_offset_, critic_, critic_offset_);
  normalizer_ = source.normalizer_;
  config_.observation_clip = source.config_.observation_clip;
}

template <typename Scalar>
void ActorCritic<Scalar>::copyHeadFrom(const ActorCritic& source, int head) {
  auto refuse = [](const std::string& what) {
    throw std::invalid_argument("ActorCritic::copyHeadFrom: " + what);
  };
  if (!config_.alpha_blend) refuse("this network has one head (policy.alpha_blend is off)");
  if (head < 0 || head > 1) refuse("head " + std::to_string(head) + " is not 0 or 1");
  if (source.config_.alpha_conditioned) refuse("the source takes alpha; a head takes the observation alone");
  if (!source.action_space_.sameAs(action_space_)) refuse("the source has another action space");
  if (source.observationSize() != observationSize()) refuse("the source has another observation size");
  if (source.config_.hidden_sizes != config_.hidden_sizes) refuse("the source has other hidden_sizes");
  if (source.config_.activation != config_.activation) refuse("the source has another activation");
  if (source.config_.normalize_observations != config_.normalize_observations)
    refuse("one network normalises observations and the other does not");
  const nn::Mlp<Scalar>& mlp = actor_.head();
  const int offset = actor_.headOffset(head);
  parameters_.segment(offset, mlp.numParameters()) = source.parameters_.segment(0, mlp.numParameters());
  if (!config_.normalize_observations) return;
  // The source sees z0 = (x - m0) / s0; this network feeds z1 = (x - m1) / s1, so
  // z0 = z1 * s1 / s0 + (m1 - m0) / s0, and W z0 + b = (W diag(s1 / s0)) z1 + (W (m1 - m0) / s0 + b).
  const int rows = mlp.sizes()[1], cols = observationSize();
  const Eigen::ArrayXd s0 = (source.normalizer_.variance().array() + source.normalizer_.epsilon()).sqrt();
  const Eigen::ArrayXd s1 = (normalizer_.variance().array() + normalizer_.epsilon()).sqrt();
  const Eigen::VectorXd shift = ((normalizer_.mean() - source.normalizer_.mean()).array() / s0).matrix();
  Eigen::Map<Mat> w(parameters_.data() + offset, rows, cols);
  Eigen::Map<Vec> b(parameters_.data() + offset + rows * cols, rows);
  const Eigen::MatrixXd w0 = w.template cast<double>();
  b += (w0 * shift).template cast<Scalar>();
  w = (w0 * (s1 / s0).matrix().asDiagonal()).template cast<Scalar>();
}

template class ActorCritic<float>;
template class ActorCritic<double>;

}  // namespace rcbc::rl
