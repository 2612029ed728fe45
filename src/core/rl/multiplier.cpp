#include "rcbc/rl/multiplier.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/nn/logistic.h"
#include "rcbc/nn/trainable_mlp.h"
#include "rcbc/rl/trainer.h"

namespace rcbc::rl {

namespace {

// A multiplier table saved under "multiplier/" (loaded only when the sizes match, so a
// checkpoint of another multiplier layout leaves the initial values).
void saveTable(nn::Checkpoint& checkpoint, const LagrangeMultiplier& table) {
  table.save(checkpoint, "multiplier/");
}
void loadTable(const nn::Checkpoint& checkpoint, LagrangeMultiplier& table) {
  table.loadIfSameSize(checkpoint, "multiplier/");
}

// The discrete state of each demonstrated observation, once the agent has visited it (-1 before).
class DemonstrationStates {
 public:
  void resolve(const Eigen::Ref<const Eigen::MatrixXd>& observations, const ObservationStates* visited) {
    if (static_cast<Eigen::Index>(states_.size()) != observations.cols())
      states_.assign(observations.cols(), -1);
    if (visited == nullptr) return;
    for (Eigen::Index j = 0; j < observations.cols(); ++j) {
      if (states_[j] >= 0) continue;
      const auto it = visited->find(observationKey(observations.col(j)));
      if (it != visited->end()) states_[j] = it->second;
    }
  }
  int operator[](int j) const { return j < static_cast<int>(states_.size()) ? states_[j] : -1; }
  void save(nn::Checkpoint& checkpoint) const {
    Eigen::VectorXd v(states_.size());
    for (std::size_t j = 0; j < states_.size(); ++j) v[j] = states_[j];
    checkpoint.addTensor("multiplier/demo_states", v);
  }
  void load(const nn::Checkpoint& checkpoint) {
    if (!checkpoint.hasTensor("multiplier/demo_states")) return;
    const nn::Tensor& t = checkpoint.tensor("multiplier/demo_states");
    states_.assign(t.data.begin(), t.data.end());
  }

 private:
  std::vector<int> states_;
};

class GlobalMultiplier : public Multiplier {
 public:
  explicit GlobalMultiplier(const RcbcConfig& config) : config_(config), table_(1, config.lagrange) {}
  void update(const Rollout&, const ConstraintReport& report) override {
    if (std::isfinite(report.constraint))
      table_.update(report.constraint / constraintScale(config_, report.threshold));
  }
  void pairValues(const Rollout& rollout, Eigen::VectorXf& out) override {
    out.setConstant(rollout.size(), static_cast<float>(table_.value()));
  }
  float demoValue(int, double) const override { return static_cast<float>(table_.value()); }
  double valueAt(const Eigen::Ref<const Eigen::MatrixXf>&, int, double) const override {
    return table_.value();
  }
  const LagrangeMultiplier* lagrange() const override { return &table_; }
  void save(nn::Checkpoint& checkpoint) const override { saveTable(checkpoint, table_); }
  void load(const nn::Checkpoint& checkpoint) override { loadTable(checkpoint, table_); }

 private:
  RcbcConfig config_;
  LagrangeMultiplier table_;
};

class TabularMultiplier : public Multiplier {
 public:
  TabularMultiplier(const RcbcConfig& config, int states)
      : config_(config), table_(states, config.lagrange) {}
  void update(const Rollout& rollout, const ConstraintReport& report) override {
    const int states = table_.numStates();
    std::vector<double> c_mean(states, 0.0);
    std::vector<int> count(states, 0);
    for (int t = 0; t < rollout.size(); ++t) {
      const int s = rollout.buffer.discrete_states[t];
      if (s < 0 || s >= states || !std::isfinite(report.pair_constraint[t])) continue;
      c_mean[s] += report.pair_constraint[t];
      ++count[s];
    }
    const double scale = constraintScale(config_, report.threshold);
    for (int s = 0; s < states; ++s) {
      if (count[s] > 0) c_mean[s] /= count[s] * scale;
    }
    table_.update(c_mean, count);
  }
  void pairValues(const Rollout& rollout, Eigen::VectorXf& out) override {
    out.resize(rollout.size());
    for (int t = 0; t < rollout.size(); ++t)
      out[t] = static_cast<float>(at(rollout.buffer.discrete_states[t]));
  }
  void prepareDemonstrations(const DemonstrationInputs& demonstrations, const Rollout& rollout) override {
    demo_states_.resolve(demonstrations.observations(), rollout.observation_states);
  }
  float demoValue(int j, double) const override { return static_cast<float>(at(demo_states_[j])); }
  double valueAt(const Eigen::Ref<const Eigen::MatrixXf>&, int s, double) const override { return at(s); }
  const LagrangeMultiplier* lagrange() const override { return &table_; }
  void save(nn::Checkpoint& checkpoint) const override {
    saveTable(checkpoint, table_);
    demo_states_.save(checkpoint);
  }
  void load(const nn::Checkpoint& checkpoint) override {
    loadTable(checkpoint, table_);
    demo_states_.load(checkpoint);
  }

 private:
  // A state never visited carries no constraint information: the initial lambda.
  double at(int s) const { return s >= 0 ? table_.value(s) : table_.config().initial; }
  RcbcConfig config_;
  LagrangeMultiplier table_;
  DemonstrationStates demo_states_;
};

class NetworkMultiplier : public Multiplier {
 public:
  NetworkMultiplier(const RcbcConfig& config, int observation_size, std::uint64_t seed)
      : config_(config), observation_size_(observation_size) {
    std::vector<int> sizes{observation_size};
    sizes.insert(sizes.end(), config.multiplier_hidden.begin(), config.multiplier_hidden.end());
    sizes.push_back(1);
    Rng init_rng(deriveSeed(seed, 6));
    net_ = nn::TrainableMlp(sizes, init_rng, 0.01, config.multiplier_learning_rate);
    // Output bias = softplus^-1(initial), so lambda(s) starts near the initial value everywhere.
    const double initial = std::max(1e-3, config.lagrange.initial);
    Eigen::VectorXf& params = net_.parameters();
    params[params.size() - 1] = static_cast<float>(initial + std::log(-std::expm1(-initial)));
  }
  // Minimises mean_t lambda(s_t) * C_t / scale over the pairs with an estimate.
  void update(const Rollout& rollout, const ConstraintReport& report) override {
    std::vector<int> pairs;
    for (int t = 0; t < rollout.size(); ++t) {
      if (std::isfinite(report.pair_constraint[t])) pairs.push_back(t);
    }
    if (pairs.empty()) return;
    const double scale = constraintScale(config_, report.threshold);
    Eigen::MatrixXf inputs(observation_size_, pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k)
      inputs.col(k) = rollout.buffer.inputs.col(pairs[k]).head(observation_size_);
    Eigen::MatrixXf dz(1, pairs.size());
    for (int epoch = 0; epoch < config_.multiplier_epochs; ++epoch) {
      const auto& z = net_.forward(inputs);
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        dz(0, k) = static_cast<float>(nn::sigmoid(z(0, k)) * report.pair_constraint[pairs[k]] /
                                      (scale * pairs.size()));
      }
      net_.step(dz);
    }
  }
  void pairValues(const Rollout& rollout, Eigen::VectorXf& out) override {
    evaluate(rollout.buffer.inputs.topRows(observation_size_), out);
    out.conservativeResize(rollout.size());
  }
  void prepareDemonstrations(const DemonstrationInputs& demonstrations, const Rollout&) override {
    if (!demonstrations.empty()) evaluate(demonstrations.inputs().topRows(observation_size_), demo_values_);
  }
  float demoValue(int j, double) const override { return demo_values_[j]; }
  double valueAt(const Eigen::Ref<const Eigen::MatrixXf>& rows, int, double) const override {
    return nn::softplus(net_.forward(rows)(0, 0));
  }
  void save(nn::Checkpoint& checkpoint) const override { net_.save(checkpoint, "lambda_network/"); }
  void load(const nn::Checkpoint& checkpoint) override { net_.load(checkpoint, "lambda_network/"); }

 private:
  void evaluate(const Eigen::MatrixXf& rows, Eigen::VectorXf& out) const {
    const auto& z = net_.forward(rows);
    out.resize(rows.cols());
    for (Eigen::Index t = 0; t < rows.cols(); ++t) out[t] = static_cast<float>(nn::softplus(z(0, t)));
  }
  RcbcConfig config_;
  int observation_size_;
  nn::TrainableMlp net_;
  Eigen::VectorXf demo_values_;
};

// Entry k of the alpha list owns lambda[k * cells + s] (cells = 1 unless tabular).
class AlphaBinnedMultiplier : public Multiplier {
 public:
  AlphaBinnedMultiplier(const RcbcConfig& config, bool tabular, int cells)
      : config_(config),
        tabular_(tabular),
        cells_(cells),
        table_(static_cast<int>(config.alpha_samples.size()) * cells, config.lagrange) {}
  void update(const Rollout& rollout, const ConstraintReport& report) override {
    const int bins = static_cast<int>(config_.alpha_samples.size());
    std::vector<double> c_mean(tabular_ ? table_.numStates() : bins, 0.0);
    std::vector<int> count(c_mean.size(), 0);
    if (tabular_) {
      for (int t = 0; t < rollout.size(); ++t) {
        const int s = rollout.buffer.discrete_states[t];
        if (s < 0 || !std::isfinite(report.pair_constraint[t])) continue;
        const int k = nearest(rollout.pair_alpha[t]);
        const int i = index(k, s);
        c_mean[i] += report.pair_constraint[t] / binScale(k);
        ++count[i];
      }
      for (std::size_t i = 0; i < c_mean.size(); ++i) {
        if (count[i] > 0) c_mean[i] /= count[i];
      }
    } else {
      for (std::size_t e = 0; e < report.episode_constraint.size(); ++e) {
        const int k = nearest(report.episode_alpha[e]);
        c_mean[k] += report.episode_constraint[e];
        ++count[k];
      }
      for (int k = 0; k < bins; ++k) {
        if (count[k] > 0) c_mean[k] /= count[k] * binScale(k);
      }
    }
    table_.update(c_mean, count);
  }
  void pairValues(const Rollout& rollout, Eigen::VectorXf& out) override {
    out.resize(rollout.size());
    for (int t = 0; t < rollout.size(); ++t) {
      out[t] =
          static_cast<float>(binValue(nearest(rollout.pair_alpha[t]), rollout.buffer.discrete_states[t]));
    }
  }
  void prepareDemonstrations(const DemonstrationInputs& demonstrations, const Rollout& rollout) override {
    if (tabular_) demo_states_.resolve(demonstrations.observations(), rollout.observation_states);
  }
  float demoValue(int j, double alpha) const override {
    return static_cast<float>(binValue(nearest(alpha), demo_states_[j]));
  }
  double valueAt(const Eigen::Ref<const Eigen::MatrixXf>&, int s, double alpha) const override {
    return binValue(nearest(alpha), s);
  }
  std::vector<double> valuePerAlpha() const override {
    std::vector<double> out;
    for (std::size_t k = 0; k < config_.alpha_samples.size(); ++k) {
      double sum = 0.0;
      for (int s = 0; s < cells_; ++s) sum += table_.value(index(static_cast<int>(k), s));
      out.push_back(sum / cells_);
    }
    return out;
  }
  const LagrangeMultiplier* lagrange() const override { return &table_; }
  void save(nn::Checkpoint& checkpoint) const override {
    saveTable(checkpoint, table_);
    if (tabular_) demo_states_.save(checkpoint);
  }
  void load(const nn::Checkpoint& checkpoint) override {
    loadTable(checkpoint, table_);
    if (tabular_) demo_states_.load(checkpoint);
  }

 private:
  int index(int k, int s) const { return k * cells_ + (cells_ > 1 && s >= 0 ? s : 0); }
  // A cell never visited (tabular, s < 0) carries no constraint information: the initial lambda.
  double binValue(int k, int s) const {
    return cells_ > 1 && s < 0 ? table_.config().initial : table_.value(index(k, s));
  }
  double binScale(int k) const {
    return constraintScale(config_, rewardThreshold(config_, config_.alpha_samples[k]));
  }
  int nearest(double alpha) const {
    int best = 0;
    for (int k = 1; k < static_cast<int>(config_.alpha_samples.size()); ++k) {
      if (std::abs(config_.alpha_samples[k] - alpha) < std::abs(config_.alpha_samples[best] - alpha))
        best = k;
    }
    return best;
  }
  RcbcConfig config_;
  bool tabular_;
  int cells_;
  LagrangeMultiplier table_;
  DemonstrationStates demo_states_;
};

}  // namespace

std::unique_ptr<Multiplier> makeMultiplier(const RcbcConfig& config, const Policy& policy,
                                           const envs::Env& env, std::uint64_t seed) {
  const bool tabular = config.multiplier == MultiplierKind::Tabular;
  if (tabular && env.numDiscreteStates() <= 0) {
    throw std::invalid_argument("Trainer: a tabular lambda needs a discrete env; " + env.name() +
                                " reports no discrete states (use multiplier: network)");
  }
  if (!config.alpha_samples.empty())
    return std::make_unique<AlphaBinnedMultiplier>(config, tabular, tabular ? env.numDiscreteStates() : 1);
  if (tabular) return std::make_unique<TabularMultiplier>(config, env.numDiscreteStates());
  if (config.multiplier == MultiplierKind::Network)
    return std::make_unique<NetworkMultiplier>(config, policy.observationSize(), seed);
  return std::make_unique<GlobalMultiplier>(config);
}

}  // namespace rcbc::rl
