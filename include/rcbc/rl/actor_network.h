#pragma once
// The actor's output network (Gaussian mean for Box actions, logits for Discrete ones), in one
// of two forms over the same flat parameter vector:
//   single:      one MLP over the whole input (the observation, plus alpha when conditioned);
//   alpha blend: two MLPs ("heads") over the observation alone, mixed by the alpha input row,
//                out = (1 - w) * head0(s) + w * head1(s), w = clamp(alpha, 0, 1).
// Why the blend: on TORCS a single alpha-conditioned network drove alike at every alpha, since
// the cloning term's gradient, ~100x the reward term's, moves the shared weights and one input
// column cannot pull one end away from it. In the blend, alpha = 0 trains only head 0 and
// alpha = 1 only head 1, so the two ends of the threshold cannot pull each other together, and
// an alpha between them mixes the two ends' actions.
#include <Eigen/Core>
#include <vector>

#include "rcbc/common/random.h"
#include "rcbc/nn/mlp.h"

namespace rcbc::rl {

template <typename Scalar>
struct ActorCache {
  nn::MlpCache<Scalar> heads[2];
  nn::Matrix<Scalar> out, d_head;
  nn::RowVector<Scalar> weight;  // w per column (blend only)
};

template <typename Scalar>
class ActorNetwork {
 public:
  using Mat = nn::Matrix<Scalar>;

  ActorNetwork() = default;
  // sizes = {input, hidden..., output}; blended: the input's last row is alpha, and each head
  // takes the rows before it (std::invalid_argument for an input of one row).
  ActorNetwork(std::vector<int> sizes, nn::Activation hidden, bool blended);

  bool blended() const { return blended_; }
  int numHeads() const { return blended_ ? 2 : 1; }
  const nn::Mlp<Scalar>& head() const { return head_; }  // the layout of each head
  int headOffset(int head) const { return head * head_.numParameters(); }
  int inputSize() const { return head_.inputSize() + (blended_ ? 1 : 0); }
  int outputSize() const { return head_.outputSize(); }
  int numParameters() const { return numHeads() * head_.numParameters(); }
  std::vector<int> sizes() const {  // as given to the constructor
    std::vector<int> s = head_.sizes();
    s.front() = inputSize();
    return s;
  }

  void initialize(Scalar* params, Rng& rng, double hidden_gain, double output_gain) const;
  // Returns the output (outputSize() x batch); cache holds what backward() needs.
  const Mat& forward(const Scalar* params, const Eigen::Ref<const Mat>& input,
                     ActorCache<Scalar>& cache) const;
  // ADDS dLoss/dParams into grad, from d_output of the last forward() with this cache.
  void backward(const Scalar* params, ActorCache<Scalar>& cache, const Eigen::Ref<const Mat>& d_output,
                Scalar* grad) const;

 private:
  nn::Mlp<Scalar> head_;
  bool blended_ = false;
};

extern template class ActorNetwork<float>;
extern template class ActorNetwork<double>;

}  // namespace rcbc::rl
