#include "rcbc/rl/actor_network.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rcbc::rl {

template <typename Scalar>
ActorNetwork<Scalar>::ActorNetwork(std::vector<int> sizes, nn::Activation hidden, bool blended,
                                   const std::vector<double>& correction)
    : blended_(blended), correction_scale_(correction) {
  if (corrected() && !blended)
    throw std::invalid_argument("ActorNetwork: a correction needs the alpha blend (it corrects the mix)");
  if (corrected()) {
    const bool finite = std::all_of(correction.begin(), correction.end(),
                                    [](double m) { return std::isfinite(m) && m >= 0.0; });
    if (sizes.empty() || static_cast<int>(correction.size()) != sizes.back() || !finite ||
        std::all_of(correction.begin(), correction.end(), [](double m) { return m == 0.0; })) {
      std::string got;
      for (double m : correction) got += (got.empty() ? "" : ", ") + std::to_string(m);
      throw std::invalid_argument("ActorNetwork: the correction needs one finite scale >= 0 per output (" +
                                  std::to_string(sizes.empty() ? 0 : sizes.back()) + "), not all 0; got [" +
                                  got + "]");
    }
    scale_ =
        Eigen::Map<const Eigen::VectorXd>(correction.data(), static_cast<Eigen::Index>(correction.size()))
            .cast<Scalar>();
  }
  if (blended) {
    if (sizes.empty() || sizes.front() < 2)
      throw std::invalid_argument("ActorNetwork: an alpha blend needs an input of the observation and alpha");
    if (corrected()) correction_ = nn::Mlp<Scalar>(sizes, hidden);
    --sizes.front();  // the heads do not see alpha
  }
  head_ = nn::Mlp<Scalar>(std::move(sizes), hidden);
}

template <typename Scalar>
void ActorNetwork<Scalar>::initialize(Scalar* params, Rng& rng, double hidden_gain,
                                      double output_gain) const {
  for (int h = 0; h < numHeads(); ++h)
    head_.initialize(params + headOffset(h), rng, hidden_gain, output_gain);
  if (corrected()) correction_.initialize(params + correctionOffset(), rng, hidden_gain, 0.0);
}

template <typename Scalar>
const typename ActorNetwork<Scalar>::Mat& ActorNetwork<Scalar>::forward(const Scalar* params,
                                                                        const Eigen::Ref<const Mat>& input,
                                                                        ActorCache<Scalar>& cache) const {
  if (!blended_) return head_.forward(params, input, cache.heads[0]);
  const int obs = head_.inputSize();
  cache.weight = input.row(obs).cwiseMax(Scalar(0)).cwiseMin(Scalar(1));
  const Mat& out0 = head_.forward(params, input.topRows(obs), cache.heads[0]);
  const Mat& out1 = head_.forward(params + headOffset(1), input.topRows(obs), cache.heads[1]);
  // (1 - w) out0 + w out1, not out0 + w (out1 - out0): at w = 1 that rounds away from out1, and
  // alpha 1 must drive exactly as the speed end it was composed from (w = 0 as the comfort end).
  cache.out =
      out0 * (Scalar(1) - cache.weight.array()).matrix().asDiagonal() + out1 * cache.weight.asDiagonal();
  if (corrected()) {
    cache.correction = (Scalar(4) * cache.weight.array() * (Scalar(1) - cache.weight.array())).matrix();
    cache.out += scale_.asDiagonal() *
                 correction_.forward(params + correctionOffset(), input, cache.heads[2]) *
                 cache.correction.asDiagonal();
  }
  return cache.out;
}

template <typename Scalar>
void ActorNetwork<Scalar>::backward(const Scalar* params, ActorCache<Scalar>& cache,
                                    const Eigen::Ref<const Mat>& d_output, Scalar* grad) const {
  if (!blended_) {
    head_.backward(params, cache.heads[0], d_output, grad);
    return;
  }
  if (corrected()) {
    cache.d_head = scale_.asDiagonal() * d_output * cache.correction.asDiagonal();
    correction_.backward(params + correctionOffset(), cache.heads[2], cache.d_head,
                         grad + correctionOffset());
  }
  // d/d head1 = w d_output, d/d head0 = (1 - w) d_output = d_output - w d_output.
  cache.d_head = d_output * cache.weight.asDiagonal();
  head_.backward(params + headOffset(1), cache.heads[1], cache.d_head, grad + headOffset(1));
  cache.d_head = d_output - cache.d_head;
  head_.backward(params, cache.heads[0], cache.d_head, grad);
}

template class ActorNetwork<float>;
template class ActorNetwork<double>;

}  // namespace rcbc::rl
