#pragma once
// Running mean/variance of observations (Welford, with the parallel merge of Chan et al.),
// used to normalise inputs: clip((x - mean) / sqrt(var + eps), -clip, clip). Saved in checkpoints.
#include <Eigen/Core>
#include <string>

namespace rcbc::nn {

class Checkpoint;

class RunningNormalizer {
 public:
  RunningNormalizer() = default;
  explicit RunningNormalizer(int size, double clip = 10.0, double epsilon = 1e-8);

  int size() const { return static_cast<int>(mean_.size()); }
  double count() const { return count_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  // Population variance (M2 / count); 1 before any sample so an untrained normaliser is the identity.
  Eigen::VectorXd variance() const;
  double clip() const { return clip_; }

  void update(const Eigen::Ref<const Eigen::VectorXd>& x);
  // Batch update, columns are samples.
  void updateBatch(const Eigen::Ref<const Eigen::MatrixXd>& batch);
  // Merges statistics gathered elsewhere (parallel algorithm).
  void merge(double count, const Eigen::VectorXd& mean, const Eigen::VectorXd& m2);
  void merge(const RunningNormalizer& other) { merge(other.count_, other.mean_, other.m2_); }
  // Replaces the statistics (a copy sent over the wire: rollout workers); clip and epsilon stay.
  // std::invalid_argument when the sizes differ or count is negative or not finite.
  void setState(double count, const Eigen::VectorXd& mean, const Eigen::VectorXd& m2);

  // out = clip((x - mean) / sqrt(var + eps)); x and out are features x batch, any Scalar.
  template <typename Derived, typename OutDerived>
  void normalize(const Eigen::MatrixBase<Derived>& x, Eigen::MatrixBase<OutDerived> const& out) const;

  // Tensors "<prefix>count", "<prefix>mean", "<prefix>m2", "<prefix>clip".
  void save(Checkpoint& checkpoint, const std::string& prefix) const;
  // Throws std::runtime_error naming the tensor if missing or of the wrong size.
  static RunningNormalizer load(const Checkpoint& checkpoint, const std::string& prefix);

  const Eigen::VectorXd& m2() const { return m2_; }
  double epsilon() const { return epsilon_; }

 private:
  void refreshScale();
  Eigen::VectorXd mean_, m2_;
  Eigen::VectorXd inv_std_;  // cached 1/sqrt(var + eps)
  double count_ = 0.0;
  double clip_ = 10.0;
  double epsilon_ = 1e-8;
};

template <typename Derived, typename OutDerived>
void RunningNormalizer::normalize(const Eigen::MatrixBase<Derived>& x,
                                  Eigen::MatrixBase<OutDerived> const& out_const) const {
  using OutScalar = typename OutDerived::Scalar;
  auto& out = const_cast<Eigen::MatrixBase<OutDerived>&>(out_const);
  const Eigen::Index n = x.rows();
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      double z = (static_cast<double>(x(i, j)) - mean_[i]) * inv_std_[i];
      z = z < -clip_ ? -clip_ : (z > clip_ ? clip_ : z);
      out(i, j) = static_cast<OutScalar>(z);
    }
  }
}

}  // namespace rcbc::nn
