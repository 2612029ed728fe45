#include "rcbc/rl/ppo_update.h"

#include <algorithm>
#include <cmath>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/nn/distributions.h"
#include "rcbc/rl/trainer.h"

namespace rcbc::rl {

void shuffle(std::vector<int>& values, Rng& rng) {
  for (int i = static_cast<int>(values.size()) - 1; i > 0; --i)
    std::swap(values[i], values[uniformIndex(rng, i + 1)]);
}

Eigen::VectorXf smoothnessWeights(const PpoConfig& config) {
  const std::vector<double>& w = config.smoothness_weights;
  return Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size())).cast<float>();
}

PpoUpdate::PpoUpdate(int num_parameters, const PpoConfig& config)
    : clip_range_(config.clip_range),
      value_coef_(config.value_coef),
      entropy_coef_(config.entropy_coef),
      max_grad_norm_(config.max_grad_norm),
      minibatch_size_(config.minibatch_size),
      epochs_(config.epochs),
      normalize_advantages_(config.normalize_advantages),
      action_smoothness_(config.action_smoothness),
      action_smoothness_order_(config.action_smoothness_order),
      spatial_smoothness_(config.spatial_smoothness),
      spatial_noise_(config.spatial_noise) {
  smoothness_.weights = smoothnessWeights(config);
  spatial_.weights = smoothness_.weights;
  nn::AdamConfig adam_config;
  adam_config.learning_rate = config.learning_rate;
  adam_ = nn::Adam<float>(num_parameters, adam_config);
  grad_.resize(num_parameters);
}

UpdateSummary PpoUpdate::run(Policy& policy, const RolloutBuffer& buffer, Rng& rng, UpdateTerms& terms) {
  const int steps = buffer.size;
  LossCoefficients coefficients;
  coefficients.clip_range = clip_range_;
  coefficients.value_coef = value_coef_;
  coefficients.entropy_coef = entropy_coef_;
  const int minibatch = std::min(minibatch_size_, steps);
  order_.resize(steps);
  UpdateSummary sum;
  int batches = 0, bc_batches = 0;
  for (int epoch = 0; epoch < epochs_; ++epoch) {
    for (int i = 0; i < steps; ++i) order_[i] = i;
    shuffle(order_, rng);
    for (int start = 0; start < steps; start += minibatch) {
      const int n = std::min(minibatch, steps - start);
      PpoBatch<float>& b = batch_;
      b.inputs.resize(policy.inputSize(), n);
      b.actions.resize(policy.actionSize(), n);
      b.old_log_probs.resize(n);
      b.advantages.resize(n);
      b.returns.resize(n);
      for (int k = 0; k < n; ++k) {
        const int t = order_[start + k];
        b.inputs.col(k) = buffer.inputs.col(t);
        b.actions.col(k) = buffer.actions.col(t);
        b.old_log_probs[k] = buffer.log_probs[t];
        b.advantages[k] = buffer.advantages[t];
        b.returns[k] = buffer.returns[t];
      }
      if (normalize_advantages_ && n > 1) {
        const double mean = b.advantages.mean();
        const double var = (b.advantages.array() - static_cast<float>(mean)).square().sum() / (n - 1);
        b.advantages =
            ((b.advantages.array() - static_cast<float>(mean)) / static_cast<float>(std::sqrt(var) + 1e-8))
                .matrix();
      }
      terms.actorWeights(order_.data() + start, n, b.actor_weights);
      const BcBatch<float>* bc = terms.bcBatch(rng);
      const SmoothnessBatch<float>* smooth = nullptr;
      if (action_smoothness_ > 0.0) {
        gatherSmoothnessRuns(buffer, order_.data() + start, n, action_smoothness_order_, smoothness_);
        smoothness_.coef = action_smoothness_;
        terms.weighSmoothnessRuns(smoothness_);
        smooth = &smoothness_;
      }
      const LossReport r = policy.lossAndGradient(&b, bc, coefficients, grad_, smooth);
      if (spatial_smoothness_ > 0.0) addSpatialSmoothness(policy, b.inputs, rng);
      if (const SmoothnessBatch<float>* demo = terms.smoothnessBatch(rng))
        policy.addSmoothnessGradient(*demo, grad_);
      if (const int frozen = policy.frozenParameters()) grad_.head(frozen).setZero();  // Adam: no step
      nn::clipGradientNorm<float>(grad_, max_grad_norm_);
      adam_.step(policy.parameters(), grad_);
      sum.policy_loss += r.policy_loss;
      sum.value_loss += r.value_loss;
      sum.entropy += r.entropy;
      sum.bc_nll += r.bc_nll;
      sum.bc_trimmed += r.bc_trimmed;
      sum.approx_kl += r.approx_kl;
      sum.clip_fraction += r.clip_fraction;
      sum.action_change += r.action_change;
      ++batches;
      if (bc != nullptr) ++bc_batches;
    }
  }
  for (double* v : {&sum.policy_loss, &sum.value_loss, &sum.entropy, &sum.bc_nll, &sum.bc_trimmed,
                    &sum.approx_kl, &sum.clip_fraction, &sum.action_change})
    *v /= batches;
  sum.with_bc = bc_batches > 0;
  return sum;
}

void PpoUpdate::gatherSmoothnessRuns(const RolloutBuffer& buffer, const int* starts, int count, int order,
                                     SmoothnessBatch<float>& out) {
  const auto fits = [&](int t) {
    for (int j = t; j < t + order; ++j)
      if (j + 1 >= buffer.size || buffer.episodeEnds(j) || buffer.cut[j]) return false;
    return true;
  };
  int m = 0;
  for (int k = 0; k < count; ++k) m += fits(starts[k]) ? 1 : 0;
  out.order = order;
  out.run_weights.resize(0);  // freshly gathered runs are unweighted
  for (int j = 0; j <= order; ++j) out.steps[j].resize(buffer.inputs.rows(), m);
  m = 0;
  for (int k = 0; k < count; ++k) {
    const int t = starts[k];
    if (!fits(t)) continue;
    for (int j = 0; j <= order; ++j) out.steps[j].col(m) = buffer.inputs.col(t + j);
    ++m;
  }
}

void PpoUpdate::addSpatialSmoothness(const Policy& policy, const Eigen::MatrixXf& inputs, Rng& rng) {
  spatial_.order = 1;
  spatial_.coef = spatial_smoothness_;
  spatial_.steps[0] = inputs;
  spatial_.steps[1] = inputs;
  for (int j = 0; j < inputs.cols(); ++j)
    for (int i = 0; i < policy.observationSize(); ++i)
      spatial_.steps[1](i, j) += static_cast<float>(spatial_noise_ * nn::standardNormal(rng));
  policy.addSmoothnessGradient(spatial_, grad_);
}

void PpoUpdate::save(nn::Checkpoint& checkpoint) const {
  checkpoint.addTensor("adam/m", adam_.firstMoment());
  checkpoint.addTensor("adam/v", adam_.secondMoment());
  checkpoint.addScalar("adam/t", static_cast<double>(adam_.stepCount()));
}

void PpoUpdate::load(const nn::Checkpoint& checkpoint) {
  if (!checkpoint.hasTensor("adam/m")) return;
  const auto n = grad_.size();
  adam_.setState(static_cast<long long>(checkpoint.scalar("adam/t")),
                 checkpoint.tensor("adam/m", n, 1).matrix().cast<float>(),
                 checkpoint.tensor("adam/v", n, 1).matrix().cast<float>());
}

}  // namespace rcbc::rl
