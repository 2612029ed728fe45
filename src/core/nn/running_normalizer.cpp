#include "rcbc/nn/running_normalizer.h"

#include <cmath>
#include <stdexcept>

#include "rcbc/nn/checkpoint.h"

namespace rcbc::nn {

RunningNormalizer::RunningNormalizer(int size, double clip, double epsilon)
    : mean_(Eigen::VectorXd::Zero(size)), m2_(Eigen::VectorXd::Zero(size)), clip_(clip), epsilon_(epsilon) {
  if (size < 0) throw std::invalid_argument("RunningNormalizer: negative size");
  if (!(clip > 0.0)) throw std::invalid_argument("RunningNormalizer: clip must be positive");
  refreshScale();
}

Eigen::VectorXd RunningNormalizer::variance() const {
  if (count_ <= 0.0) return Eigen::VectorXd::Ones(size());
  return m2_ / count_;
}

void RunningNormalizer::refreshScale() {
  // In place: called once per environment step, so no temporaries.
  inv_std_.resize(mean_.size());
  for (Eigen::Index i = 0; i < mean_.size(); ++i) {
    const double var = count_ > 0.0 ? m2_[i] / count_ : 1.0;
    inv_std_[i] = 1.0 / std::sqrt(var + epsilon_);
  }
}

void RunningNormalizer::update(const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (x.size() != size()) {
    throw std::invalid_argument("RunningNormalizer::update: sample has " + std::to_string(x.size()) +
                                " values, expected " + std::to_string(size()));
  }
  count_ += 1.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double delta = x[i] - mean_[i];
    mean_[i] += delta / count_;
    m2_[i] += delta * (x[i] - mean_[i]);
  }
  refreshScale();
}

void RunningNormalizer::updateBatch(const Eigen::Ref<const Eigen::MatrixXd>& batch) {
  if (batch.cols() == 0) return;
  if (batch.rows() != size()) {
    throw std::invalid_argument("RunningNormalizer::update: batch has " + std::to_string(batch.rows()) +
                                " rows, expected " + std::to_string(size()));
  }
  const double n = static_cast<double>(batch.cols());
  const Eigen::VectorXd mean = batch.rowwise().mean();
  const Eigen::VectorXd m2 = (batch.colwise() - mean).array().square().rowwise().sum();
  merge(n, mean, m2);
}

void RunningNormalizer::setState(double count, const Eigen::VectorXd& mean, const Eigen::VectorXd& m2) {
  if (mean.size() != size() || m2.size() != size() || !(count >= 0.0) || !std::isfinite(count))
    throw std::invalid_argument("RunningNormalizer::setState: " + std::to_string(mean.size()) + " means, " +
                                std::to_string(m2.size()) + " M2 values and count " + std::to_string(count) +
                                " for a normaliser of " + std::to_string(size()) + " values");
  count_ = count;
  mean_ = mean;
  m2_ = m2;
  refreshScale();
}

void RunningNormalizer::merge(double count, const Eigen::VectorXd& mean, const Eigen::VectorXd& m2) {
  if (mean.size() != size() || m2.size() != size()) {
    throw std::invalid_argument("RunningNormalizer::merge: statistics of size " +
                                std::to_string(mean.size()) + ", expected " + std::to_string(size()));
  }
  if (count <= 0.0) return;
  const double total = count_ + count;
  const Eigen::VectorXd delta = mean - mean_;
  mean_ += delta * (count / total);
  m2_ += m2 + delta.cwiseProduct(delta) * (count_ * count / total);
  count_ = total;
  refreshScale();
}

void RunningNormalizer::save(Checkpoint& checkpoint, const std::string& prefix) const {
  checkpoint.addScalar(prefix + "count", count_);
  checkpoint.addTensor(prefix + "mean", mean_);
  checkpoint.addTensor(prefix + "m2", m2_);
  checkpoint.addScalar(prefix + "clip", clip_);
  checkpoint.addScalar(prefix + "epsilon", epsilon_);
}

RunningNormalizer RunningNormalizer::load(const Checkpoint& checkpoint, const std::string& prefix) {
  const Tensor& mean = checkpoint.tensor(prefix + "mean");
  if (mean.cols != 1)
    throw std::runtime_error("checkpoint '" + checkpoint.path() + "': tensor '" + prefix +
                             "mean' is not a vector");
  RunningNormalizer out;
  try {
    out = RunningNormalizer(static_cast<int>(mean.rows), checkpoint.scalar(prefix + "clip"),
                            checkpoint.scalar(prefix + "epsilon"));
  } catch (const std::invalid_argument& e) {  // a corrupt value: name the file
    throw std::runtime_error("checkpoint '" + checkpoint.path() + "': tensor '" + prefix +
                             "clip': " + e.what());
  }
  out.mean_ = mean.matrix();
  out.m2_ = checkpoint.tensor(prefix + "m2", mean.rows, 1).matrix();
  out.count_ = checkpoint.scalar(prefix + "count");
  out.refreshScale();
  return out;
}

}  // namespace rcbc::nn
