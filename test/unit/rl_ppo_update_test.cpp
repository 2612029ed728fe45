// PpoUpdate's smoothness terms: which runs of steps the temporal one takes from a rollout; an
// update with it changes the output less from step to step, one with the spatial term less under
// input noise, than the same update without.
#include <gtest/gtest.h>

#include <cstdio>

#include "rcbc/nn/distributions.h"
#include "rcbc/rl/ppo_update.h"
#include "rcbc/rl/trainer_config.h"

using rcbc::rl::Policy;
using rcbc::rl::PpoUpdate;
using rcbc::rl::RolloutBuffer;

namespace {

rcbc::envs::Space box(int n) {
  return rcbc::envs::Space::box(Eigen::VectorXd::Constant(n, -1.0), Eigen::VectorXd::Constant(n, 1.0));
}

// A rollout of `steps` steps along a smooth random walk of the observation, with the policy's
// own sampled actions and random advantages (so PPO moves the policy).
RolloutBuffer walkRollout(const Policy& policy, int steps, rcbc::Rng& rng) {
  RolloutBuffer b;
  b.reset(policy.inputSize(), policy.actionSize(), steps);
  Eigen::VectorXf s = Eigen::VectorXf::Zero(policy.inputSize());
  Eigen::VectorXd env_action;
  Eigen::VectorXf raw(policy.actionSize());
  for (int t = 0; t < steps; ++t) {
    for (int i = 0; i < s.size(); ++i) s[i] += 0.3f * static_cast<float>(rcbc::nn::standardNormal(rng));
    b.inputs.col(t) = s;
    double log_prob = 0.0, value = 0.0;
    policy.act(b.inputs.col(t), rng, false, env_action, raw, log_prob, value);
    b.actions.col(t) = raw;
    b.log_probs[t] = static_cast<float>(log_prob);
    b.values[t] = static_cast<float>(value);
    b.advantages[t] = static_cast<float>(rcbc::nn::standardNormal(rng));
    b.returns[t] = b.values[t] + b.advantages[t];
  }
  b.size = steps;
  return b;
}

// Mean |mu(s_t) - mu(s_{t+1})|_1 over the rollout's consecutive steps.
double meanActionChange(const Policy& policy, const RolloutBuffer& b) {
  rcbc::rl::ActorCache<float> cache;
  const Eigen::MatrixXf out =
      policy.actor().forward(policy.parameters().data(), b.inputs.leftCols(b.size), cache);
  double sum = 0.0;
  for (int t = 0; t + 1 < b.size; ++t) sum += (out.col(t + 1) - out.col(t)).cwiseAbs().sum();
  return sum / (b.size - 1);
}

struct NoTerms : rcbc::rl::UpdateTerms {};

// A 16-16 policy (one fixed start) after 10 PPO updates of 4 epochs on random walks, with `ppo`'s
// smoothness settings.
Policy trainOnWalks(rcbc::rl::PpoConfig ppo) {
  rcbc::Rng init(5);
  rcbc::rl::ActorCriticConfig cfg;
  cfg.hidden_sizes = {16, 16};
  Policy policy(box(4), box(2), cfg, init);
  ppo.epochs = 4;
  PpoUpdate update(policy.numParameters(), ppo);
  rcbc::Rng rng(9);
  NoTerms terms;
  for (int iteration = 0; iteration < 10; ++iteration)
    update.run(policy, walkRollout(policy, 512, rng), rng, terms);
  return policy;
}

}  // namespace

TEST(PpoUpdateTest, SmoothnessRunsStayInsideEpisodesAndEnvs) {
  RolloutBuffer b;
  b.reset(2, 1, 6);
  b.size = 6;
  for (int t = 0; t < 6; ++t) b.inputs.col(t).setConstant(static_cast<float>(t));
  b.terminated[1] = 1;  // 1 -> 2 crosses an episode end
  b.truncated[3] = 1;   // 3 -> 4 too
  b.cut[4] = 1;         // 4 -> 5 crosses to another env's slice; 5 is the last step
  rcbc::rl::SmoothnessBatch<float> out;
  const int starts[] = {5, 0, 1, 2, 3, 4};
  PpoUpdate::gatherSmoothnessRuns(b, starts, 6, 1, out);
  ASSERT_EQ(out.size(), 2);
  EXPECT_EQ(out.steps[0](0, 0), 0.0f);
  EXPECT_EQ(out.steps[1](0, 0), 1.0f);
  EXPECT_EQ(out.steps[0](0, 1), 2.0f);
  EXPECT_EQ(out.steps[1](0, 1), 3.0f);
  // Second differences need three steps of one episode: none here, one once step 1 goes on.
  PpoUpdate::gatherSmoothnessRuns(b, starts, 6, 2, out);
  EXPECT_EQ(out.size(), 0);
  b.terminated[1] = 0;
  PpoUpdate::gatherSmoothnessRuns(b, starts, 6, 2, out);
  ASSERT_EQ(out.size(), 2);  // 0, 1, 2 and 1, 2, 3
  EXPECT_EQ(out.steps[0](0, 0), 0.0f);
  EXPECT_EQ(out.steps[2](0, 0), 2.0f);
  EXPECT_EQ(out.steps[0](0, 1), 1.0f);
  EXPECT_EQ(out.steps[2](0, 1), 3.0f);
}

TEST(PpoUpdateTest, SmoothnessTermMakesTheActionChangeLessBetweenSteps) {
  double change[2];
  for (int smooth = 0; smooth < 2; ++smooth) {
    rcbc::rl::PpoConfig ppo;
    ppo.action_smoothness = smooth ? 1.0 : 0.0;
    const Policy policy = trainOnWalks(ppo);
    rcbc::Rng eval_rng(11);
    change[smooth] = meanActionChange(policy, walkRollout(policy, 512, eval_rng));
  }
  std::printf("mean action change per step: without the term %.4f, with it %.4f\n", change[0], change[1]);
  // PPO on random advantages grows the output weights; the term holds the change down.
  EXPECT_LT(change[1], 0.5 * change[0]) << "without " << change[0] << ", with " << change[1];
}

TEST(PpoUpdateTest, SpatialTermMakesTheActionLessSensitiveToTheObservation) {
  double sensitivity[2];
  for (int spatial = 0; spatial < 2; ++spatial) {
    rcbc::rl::PpoConfig ppo;
    ppo.spatial_smoothness = spatial ? 1.0 : 0.0;
    ppo.spatial_noise = 0.1;
    const Policy policy = trainOnWalks(ppo);
    // Mean |mu(x) - mu(x + e)|_1 over fresh inputs and perturbations.
    rcbc::Rng eval_rng(11);
    const RolloutBuffer b = walkRollout(policy, 512, eval_rng);
    Eigen::MatrixXf perturbed = b.inputs;
    for (int i = 0; i < perturbed.size(); ++i)
      perturbed.data()[i] += 0.1f * static_cast<float>(rcbc::nn::standardNormal(eval_rng));
    rcbc::rl::ActorCache<float> c0, c1;
    const Eigen::MatrixXf a = policy.actor().forward(policy.parameters().data(), b.inputs, c0);
    const Eigen::MatrixXf p = policy.actor().forward(policy.parameters().data(), perturbed, c1);
    sensitivity[spatial] = (a - p).cwiseAbs().sum() / b.size;
  }
  std::printf("mean action change under input noise: without the term %.4f, with it %.4f\n", sensitivity[0],
              sensitivity[1]);
  EXPECT_LT(sensitivity[1], 0.7 * sensitivity[0]);  // measured: 0.4x
}
