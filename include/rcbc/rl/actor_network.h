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
//   corrected blend: the alpha blend plus a third MLP over the observation and alpha,
//                out = (1 - w) * head0(s) + w * head1(s) + 4 w (1 - w) * m * correction(s, alpha),
//                m a fixed scale per output (e.g. 1, 0, 0 on TORCS: the steering alone).
// Why the correction: two ends trained apart drive well on their own paths, but the mix of their
// actions leaves both paths in the middle of the range (on TORCS the speed head steered roughly
// off its fast path, and one seed lapped slower at alpha 0.8 than at 0.6). The correction is
// trained at the middle alphas with the ends frozen; it vanishes at w = 0 and 1, so the ends stay
// exactly the policies they were composed from. On TORCS only the steering is corrected: with the
// pedals corrected too, the speed of neighbouring alphas came out in no order (docs/reproduction.md).
#include <Eigen/Core>
#include <vector>

#include "rcbc/common/random.h"
#include "rcbc/nn/mlp.h"

namespace rcbc::rl {

template <typename Scalar>
struct ActorCache {
  nn::MlpCache<Scalar> heads[3];  // head 0, head 1, the correction
  nn::Matrix<Scalar> out, d_head;
  nn::RowVector<Scalar> weight;      // w per column (blend only)
  nn::RowVector<Scalar> correction;  // 4 w (1 - w) per column (corrected blend only)
};

template <typename Scalar>
class ActorNetwork {
 public:
  using Mat = nn::Matrix<Scalar>;

  ActorNetwork() = default;
  // sizes = {input, hidden..., output}; blended: the input's last row is alpha, and each head
  // takes the rows before it (std::invalid_argument for an input of one row); a non-empty
  // correction (needs blended; one finite scale >= 0 per output, not all 0) adds a correction MLP
  // of the same hidden sizes over the whole input.
  ActorNetwork(std::vector<int> sizes, nn::Activation hidden, bool blended,
               const std::vector<double>& correction = {});

  bool blended() const { return blended_; }
  bool corrected() const { return !correction_scale_.empty(); }
  const std::vector<double>& correctionScale() const { return correction_scale_; }  // empty: none
  int numHeads() const { return blended_ ? 2 : 1; }      // the correction is not a head
  const nn::Mlp<Scalar>& head() const { return head_; }  // the layout of each head
  int headOffset(int head) const { return head * head_.numParameters(); }
  const nn::Mlp<Scalar>& correction() const { return correction_; }  // empty unless corrected
  int correctionOffset() const { return numHeads() * head_.numParameters(); }
  int inputSize() const { return head_.inputSize() + (blended_ ? 1 : 0); }
  int outputSize() const { return head_.outputSize(); }
  int numParameters() const { return correctionOffset() + (corrected() ? correction_.numParameters() : 0); }
  std::vector<int> sizes() const {       // as given to the constructor
    std::vector<int> s = head_.sizes();  // (the correction's are these too)
    s.front() = inputSize();
    return s;
  }

  // The correction's output layer starts at zero, so a new corrected blend acts as the plain one.
  void initialize(Scalar* params, Rng& rng, double hidden_gain, double output_gain) const;
  // Returns the output (outputSize() x batch); cache holds what backward() needs.
  const Mat& forward(const Scalar* params, const Eigen::Ref<const Mat>& input,
                     ActorCache<Scalar>& cache) const;
  // ADDS dLoss/dParams into grad, from d_output of the last forward() with this cache.
  void backward(const Scalar* params, ActorCache<Scalar>& cache, const Eigen::Ref<const Mat>& d_output,
                Scalar* grad) const;

 private:
  nn::Mlp<Scalar> head_, correction_;
  bool blended_ = false;
  std::vector<double> correction_scale_;  // empty: no correction
  nn::Vector<Scalar> scale_;              // correction_scale_ as a column, for forward()/backward()
};

extern template class ActorNetwork<float>;
extern template class ActorNetwork<double>;

}  // namespace rcbc::rl
