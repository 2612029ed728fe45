// Forward + backward throughput of a 4-64-64-1 tanh MLP at minibatch 64 (float and double),
// and of the full PPO actor-critic loss (Gaussian head, 1-D action) at the same size.
#include <chrono>
#include <cstdio>

#include "rcbc/nn/mlp.h"
#include "rcbc/rl/actor_critic.h"

namespace {

template <typename Scalar>
double mlpSamplesPerSecond(int batch, double seconds) {
  rcbc::nn::Mlp<Scalar> net({4, 64, 64, 1}, rcbc::nn::Activation::Tanh);
  rcbc::Rng rng(1);
  Eigen::Matrix<Scalar, -1, 1> p(net.numParameters()), g(net.numParameters());
  net.initialize(p.data(), rng, 1.4, 1.0);
  rcbc::nn::Matrix<Scalar> x = rcbc::nn::Matrix<Scalar>::Random(4, batch);
  rcbc::nn::Matrix<Scalar> d = rcbc::nn::Matrix<Scalar>::Random(1, batch);
  rcbc::nn::MlpCache<Scalar> cache;
  long samples = 0;
  const auto start = std::chrono::steady_clock::now();
  double elapsed = 0;
  Scalar sink = 0;
  while (elapsed < seconds) {
    for (int i = 0; i < 200; ++i) {
      g.setZero();
      sink += net.forward(p.data(), x, cache)(0, 0);
      net.backward(p.data(), cache, d, g.data());
      samples += batch;
    }
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  if (sink == Scalar(12345.678)) std::printf(" ");  // keep the work observable
  return samples / elapsed;
}

double ppoLossSamplesPerSecond(int batch, double seconds) {
  rcbc::Rng rng(2);
  const auto obs =
      rcbc::envs::Space::box(Eigen::VectorXd::Constant(4, -10), Eigen::VectorXd::Constant(4, 10));
  const auto act = rcbc::envs::Space::box(Eigen::VectorXd::Constant(1, -3), Eigen::VectorXd::Constant(1, 3));
  rcbc::rl::ActorCritic<float> ac(obs, act, rcbc::rl::ActorCriticConfig{}, rng);
  rcbc::rl::PpoBatch<float> b;
  b.inputs = Eigen::MatrixXf::Random(4, batch);
  b.actions = Eigen::MatrixXf::Random(1, batch);
  ac.logProbs(b.inputs, b.actions, b.old_log_probs);
  b.advantages = Eigen::RowVectorXf::Random(batch);
  b.returns = Eigen::RowVectorXf::Random(batch);
  Eigen::VectorXf grad;
  long samples = 0;
  const auto start = std::chrono::steady_clock::now();
  double elapsed = 0;
  while (elapsed < seconds) {
    for (int i = 0; i < 100; ++i) {
      ac.lossAndGradient(&b, nullptr, rcbc::rl::LossCoefficients{}, grad);
      samples += batch;
    }
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return samples / elapsed;
}

}  // namespace

int main() {
  std::printf("4-64-64-1 tanh MLP, forward + backward, minibatch 64:\n");
  std::printf("  float : %10.0f samples/s\n", mlpSamplesPerSecond<float>(64, 1.0));
  std::printf("  double: %10.0f samples/s\n", mlpSamplesPerSecond<double>(64, 1.0));
  std::printf("  float, batch 1 (acting): %10.0f samples/s\n", mlpSamplesPerSecond<float>(1, 0.5));
  std::printf("PPO actor-critic loss + gradient (actor and critic 4-64-64, float), minibatch 64:\n");
  std::printf("  %10.0f samples/s\n", ppoLossSamplesPerSecond(64, 1.0));
  return 0;
}
