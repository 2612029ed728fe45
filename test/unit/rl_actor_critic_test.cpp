// Finite-difference checks (double) of the full PPO + value + entropy + weighted BC + temporal
// smoothness loss, for Gaussian and categorical policies; acting, checkpoint round trip and
// mismatch errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "rcbc/nn/distributions.h"
#include "rcbc/rl/actor_critic.h"

using rcbc::rl::ActorCritic;
using rcbc::rl::ActorCriticConfig;

namespace {

double relativeError(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / std::max(1e-12, a.norm() + b.norm());
}

rcbc::envs::Space box(int n, double lo, double hi) {
  return rcbc::envs::Space::box(Eigen::VectorXd::Constant(n, lo), Eigen::VectorXd::Constant(n, hi));
}

void randomize(Eigen::MatrixXd& m, rcbc::Rng& rng, double scale = 1.0) {
  for (int i = 0; i < m.size(); ++i) m.data()[i] = scale * rcbc::nn::standardNormal(rng);
}

// A BC batch of m random inputs whose demonstrated actions are the policy's mean.
rcbc::rl::BcBatch<double> bcBatchAtMean(ActorCritic<double>& ac, int m, rcbc::Rng& rng) {
  rcbc::rl::BcBatch<double> bc;
  bc.inputs.resize(ac.inputSize(), m);
  randomize(bc.inputs, rng);
  rcbc::rl::ActorCache<double> cache;
  bc.actions = ac.actor().forward(ac.parameters().data(), bc.inputs, cache);
  return bc;
}

// Alpha rows inside the blend's [0, 1] (both heads get gradient) and at its ends.
void setAlphaRow(Eigen::MatrixXd& inputs, int row) {
  const double alphas[] = {0.0, 0.25, 0.5, 0.75, 1.0, 0.4};
  for (int j = 0; j < inputs.cols(); ++j) inputs(row, j) = alphas[j % 6];
}

void checkLossGradient(bool discrete, bool alpha_conditioned, bool alpha_blend = false,
                       int smoothness_order = 1, bool corrected = false) {
  rcbc::Rng rng(17);
  const int obs = 3, n = 6, m = 5;
  const auto act_space = discrete ? rcbc::envs::Space::discrete(4) : box(2, -1, 1);
  ActorCriticConfig cfg;
  cfg.hidden_sizes = {8, 7};
  cfg.initial_log_std = -0.3;
  cfg.alpha_conditioned = alpha_conditioned;
  cfg.alpha_blend = alpha_blend;
  if (corrected) cfg.alpha_blend_correction.assign(discrete ? 4 : 2, 1.0);
  if (corrected && !discrete) cfg.alpha_blend_correction[1] = 0.5;
  ActorCritic<double> ac(box(obs, -10, 10), act_space, cfg, rng);
  // Larger output weights than the 0.01 init so the policy is far from uniform.
  for (int i = 0; i < ac.numParameters(); ++i) ac.parameters()[i] += 0.3 * rcbc::nn::standardNormal(rng);

  rcbc::rl::PpoBatch<double> ppo;
  ppo.inputs.resize(ac.inputSize(), n);
  randomize(ppo.inputs, rng);
  if (alpha_blend) setAlphaRow(ppo.inputs, obs);
  ppo.actions.resize(ac.actionSize(), n);
  if (discrete) {
    for (int j = 0; j < n; ++j) ppo.actions(0, j) = j % 4;
  } else {
    randomize(ppo.actions, rng);
  }
  ac.logProbs(ppo.inputs, ppo.actions, ppo.old_log_probs);
  // Ratios well inside and well outside the clip range (no kink within the FD step).
  const double offsets[] = {0.05, -0.5, 0.6, -0.02, 0.0, 0.4};
  for (int j = 0; j < n; ++j) ppo.old_log_probs[j] += offsets[j];
  ppo.advantages.resize(n);
  ppo.advantages << 1.0, -0.7, 0.4, 2.0, -1.5, -0.3;
  ppo.returns.resize(n);
  ppo.returns << 0.5, 1.0, -1.0, 0.2, 0.0, 3.0;
  ppo.actor_weights.resize(n);
  ppo.actor_weights << 0.2, 0.9, 0.5, 1.0, 0.3, 0.7;

  rcbc::rl::BcBatch<double> bc;
  bc.inputs.resize(ac.inputSize(), m);
  randomize(bc.inputs, rng);
  if (alpha_blend) setAlphaRow(bc.inputs, obs);
  bc.actions.resize(ac.actionSize(), m);
  if (discrete) {
    for (int j = 0; j < m; ++j) bc.actions(0, j) = (j * 3) % 4;
  } else {
    randomize(bc.actions, rng, 0.5);
  }
  bc.weights.resize(m);
  bc.weights << 0.8, 0.1, 0.5, 0.5, 0.3;

  // Temporal smoothness runs s, s', s'' near each other (as consecutive steps are), never equal.
  rcbc::rl::SmoothnessBatch<double> smooth;
  smooth.order = smoothness_order;
  for (int k = 0; k <= smooth.order; ++k) {
    smooth.steps[k].resize(ac.inputSize(), m);
    randomize(smooth.steps[k], rng, k == 0 ? 1.0 : 0.1);
    if (k > 0) smooth.steps[k] += smooth.steps[0];
    if (alpha_blend) setAlphaRow(smooth.steps[k], obs);
  }
  smooth.coef = 0.7;
  if (smoothness_order == 2) {  // per-dimension and per-run weights too (one run weighted 0)
    smooth.weights.resize(ac.actor().outputSize());
    for (int i = 0; i < smooth.weights.size(); ++i) smooth.weights[i] = 0.3 + 0.5 * i;
    smooth.run_weights.resize(m);
    smooth.run_weights << 1.0, 0.4, 0.0, 1.3, 0.7;
  }

  rcbc::rl::LossCoefficients coef;
  coef.entropy_coef = 0.05;
  Eigen::VectorXd grad;
  const auto report = ac.lossAndGradient(&ppo, &bc, coef, grad, &smooth);
  EXPECT_GT(report.action_change, 0.0);
  EXPECT_GT(report.clip_fraction, 0.0);  // some samples are clipped
  EXPECT_LT(report.clip_fraction, 1.0);

  const double h = 1e-6;
  Eigen::VectorXd fd(ac.numParameters()), unused;
  const Eigen::VectorXd p0 = ac.parameters();
  for (int i = 0; i < ac.numParameters(); ++i) {
    ac.parameters() = p0;
    ac.parameters()[i] += h;
    const double up = ac.lossAndGradient(&ppo, &bc, coef, unused, &smooth).total;
    ac.parameters()[i] -= 2 * h;
    const double down = ac.lossAndGradient(&ppo, &bc, coef, unused, &smooth).total;
    fd[i] = (up - down) / (2 * h);
  }
  ac.parameters() = p0;
  EXPECT_LT(relativeError(fd, grad), 1e-6) << (discrete ? "categorical" : "gaussian");

  // The pieces alone also check (pure PPO, pure BC, smoothness alone).
  Eigen::VectorXd g_ppo, g_bc, g_smooth;
  const double l_ppo = ac.lossAndGradient(&ppo, nullptr, coef, g_ppo).total;
  const double l_bc = ac.lossAndGradient(nullptr, &bc, coef, g_bc).total;
  const double l_smooth = ac.lossAndGradient(nullptr, nullptr, coef, g_smooth, &smooth).total;
  EXPECT_NEAR(l_ppo + l_bc + l_smooth, report.total, 1e-12);
  EXPECT_LT(relativeError(g_ppo + g_bc + g_smooth, grad), 1e-12);
  EXPECT_EQ(g_bc.tail(ac.numParameters() - ac.criticOffset()).norm(), 0.0);  // BC never touches the critic
  // The smoothness term moves the actor's outputs only: no log-std, no critic.
  EXPECT_GT(g_smooth.head(ac.logStdOffset()).norm(), 0.0);
  EXPECT_EQ(g_smooth.tail(ac.numParameters() - ac.logStdOffset()).norm(), 0.0);
}

}  // namespace

TEST(ActorCriticTest, GaussianLossGradient) { checkLossGradient(false, false); }
TEST(ActorCriticTest, CategoricalLossGradient) { checkLossGradient(true, false); }
TEST(ActorCriticTest, AlphaConditionedLossGradient) { checkLossGradient(false, true); }
TEST(ActorCriticTest, AlphaBlendLossGradient) { checkLossGradient(false, true, true); }
TEST(ActorCriticTest, AlphaBlendCategoricalLossGradient) { checkLossGradient(true, true, true); }
TEST(ActorCriticTest, SecondDifferenceSmoothnessLossGradient) { checkLossGradient(false, false, false, 2); }
TEST(ActorCriticTest, AlphaBlendSecondDifferenceSmoothnessLossGradient) {
  checkLossGradient(false, true, true, 2);
}
TEST(ActorCriticTest, CorrectedAlphaBlendLossGradient) { checkLossGradient(false, true, true, 2, true); }

// Run weights scale each run's term: all 2 doubles the loss and its gradient, a run weighted 0
// adds nothing, and a list of the wrong length is refused.
TEST(ActorCriticTest, SmoothnessRunWeightsScaleEachRun) {
  rcbc::Rng rng(11);
  ActorCriticConfig cfg;
  cfg.hidden_sizes = {6};
  const ActorCritic<double> ac(box(3, -10, 10), box(2, -5, 5), cfg, rng);
  rcbc::rl::SmoothnessBatch<double> smooth;
  smooth.order = 2;
  smooth.coef = 0.5;
  for (auto& step : smooth.steps) {
    step.resize(ac.inputSize(), 3);
    randomize(step, rng);
  }
  rcbc::rl::LossCoefficients coef;
  Eigen::VectorXd g_plain, g_double, g_first, g_first_alone;
  const double plain = ac.lossAndGradient(nullptr, nullptr, coef, g_plain, &smooth).total;
  smooth.run_weights = Eigen::VectorXd::Constant(3, 2.0);
  const double doubled = ac.lossAndGradient(nullptr, nullptr, coef, g_double, &smooth).total;
  EXPECT_GT(plain, 0.0);
  EXPECT_NEAR(doubled, 2.0 * plain, 1e-12);
  EXPECT_LT(relativeError(g_double, 2.0 * g_plain), 1e-12);
  smooth.run_weights << 3.0, 0.0, 0.0;  // the first run alone, weighted 3 (the loss is a mean over 3)
  const double first = ac.lossAndGradient(nullptr, nullptr, coef, g_first, &smooth).total;
  rcbc::rl::SmoothnessBatch<double> alone = smooth;
  alone.run_weights.resize(0);
  for (auto& step : alone.steps) step = Eigen::MatrixXd(step.leftCols(1));
  const double first_alone = ac.lossAndGradient(nullptr, nullptr, coef, g_first_alone, &alone).total;
  EXPECT_NEAR(first, first_alone, 1e-12);
  EXPECT_LT(relativeError(g_first, g_first_alone), 1e-12);
  smooth.run_weights.resize(2);
  EXPECT_THROW(ac.lossAndGradient(nullptr, nullptr, coef, g_plain, &smooth), std::invalid_argument);
}

// A corrected blend started from a plain one acts as it at every alpha (the correction's output
// layer starts at zero); with any correction it still acts as it at alpha 0 and 1, and the
// two heads and the normaliser are what a trainer must leave alone.
TEST(ActorCriticTest, CorrectedAlphaBlendKeepsItsEndsExact) {
  rcbc::Rng rng(5);
  ActorCriticConfig cfg;
  cfg.hidden_sizes = {8, 7};
  cfg.alpha_conditioned = true;
  cfg.alpha_blend = true;
  ActorCritic<double> plain(box(3, -10, 10), box(2, -5, 5), cfg, rng);
  for (int i = 0; i < plain.numParameters(); ++i)
    plain.parameters()[i] += 0.5 * rcbc::nn::standardNormal(rng);
  cfg.alpha_blend_correction = {1.0, 0.0};  // the first output corrected, the second the plain mix
  ActorCritic<double> corrected(box(3, -10, 10), box(2, -5, 5), cfg, rng);
  corrected.copyNetworkFrom(plain);
  EXPECT_EQ(corrected.frozenParameters(), plain.actor().numParameters());
  EXPECT_TRUE(corrected.frozenNormalizer());
  EXPECT_EQ(plain.frozenParameters(), 0);
  EXPECT_FALSE(plain.frozenNormalizer());
  EXPECT_EQ(corrected.parameters().head(corrected.frozenParameters()),
            plain.parameters().head(plain.actor().numParameters()));
  Eigen::VectorXd x(3);
  x << 0.3, -1.2, 2.0;
  for (double a : {0.0, 0.3, 0.5, 1.0}) {
    plain.setAlpha(a);
    corrected.setAlpha(a);
    EXPECT_EQ(corrected.actDeterministic(x), plain.actDeterministic(x)) << "new correction, alpha " << a;
  }
  const int c = corrected.actor().correctionOffset(), n = corrected.actor().correction().numParameters();
  for (int i = c; i < c + n; ++i) corrected.parameters()[i] = 0.5 * rcbc::nn::standardNormal(rng);
  for (double a : {0.0, 1.0}) {
    plain.setAlpha(a);
    corrected.setAlpha(a);
    EXPECT_EQ(corrected.actDeterministic(x), plain.actDeterministic(x)) << "alpha " << a;
  }
  plain.setAlpha(0.5);
  corrected.setAlpha(0.5);
  EXPECT_GT(std::abs(corrected.actDeterministic(x)[0] - plain.actDeterministic(x)[0]), 1e-3);
  EXPECT_EQ(corrected.actDeterministic(x)[1], plain.actDeterministic(x)[1]);  // scale 0: the mix

  // Saved and loaded, it is still the corrected blend.
  rcbc::nn::Checkpoint cp;
  corrected.save(cp);
  const ActorCritic<double> loaded = ActorCritic<double>::load(cp);
  EXPECT_EQ(loaded.config().alpha_blend_correction, cfg.alpha_blend_correction);
  EXPECT_EQ(loaded.actDeterministic(x), corrected.actDeterministic(x));
  // A plain blend cannot take a corrected one's network (it would drop the correction).
  EXPECT_THROW(plain.copyNetworkFrom(corrected), std::invalid_argument);
  ActorCriticConfig no_blend;
  no_blend.alpha_conditioned = true;
  no_blend.alpha_blend_correction = {1.0, 1.0};
  EXPECT_THROW(ActorCritic<double>(box(3, -10, 10), box(2, -5, 5), no_blend, rng), std::invalid_argument);
  for (const std::vector<double>& bad : {std::vector<double>{1.0}, std::vector<double>{0.0, 0.0},
                                         std::vector<double>{1.0, -1.0}, std::vector<double>{1.0, NAN}}) {
    ActorCriticConfig wrong = cfg;
    wrong.alpha_blend_correction = bad;
    EXPECT_THROW(ActorCritic<double>(box(3, -10, 10), box(2, -5, 5), wrong, rng), std::invalid_argument);
  }
}

// Two single-head policies with their own normalisers, composed into the heads of an
// alpha-blended one with a third normaliser: at alpha 0 it acts as the first, at alpha 1 as the
// second, in between it mixes their means; a head at alpha 0 gets no gradient from the BC term.
TEST(ActorCriticTest, AlphaBlendHeadsComeFromTwoPoliciesWithTheirNormalisers) {
  rcbc::Rng rng(11);
  ActorCriticConfig single;
  single.hidden_sizes = {8, 6};
  auto feed = [&](ActorCritic<double>& ac, double shift, double scale) {
    for (int i = 0; i < 50; ++i) {
      Eigen::Vector3d o;
      for (int k = 0; k < 3; ++k) o[k] = shift + scale * rcbc::nn::standardNormal(rng);
      ac.normalizer().update(o);
    }
  };
  ActorCritic<double> comfort(box(3, -10, 10), box(2, -5, 5), single, rng);
  ActorCritic<double> speed(box(3, -10, 10), box(2, -5, 5), single, rng);
  for (int i = 0; i < comfort.numParameters(); ++i) {
    comfort.parameters()[i] += 0.3 * rcbc::nn::standardNormal(rng);
    speed.parameters()[i] += 0.3 * rcbc::nn::standardNormal(rng);
  }
  feed(comfort, 1.0, 2.0);
  feed(speed, -0.5, 0.5);
  ActorCriticConfig blend = single;
  blend.alpha_conditioned = true;
  blend.alpha_blend = true;
  ActorCritic<double> ac(box(3, -10, 10), box(2, -5, 5), blend, rng);
  ac.copyNetworkFrom(speed);  // critic, log-std, normaliser and both heads from the speed end
  feed(ac, 0.3, 1.5);         // the normaliser moves on, as in training
  ac.copyHeadFrom(comfort, 0);
  ac.copyHeadFrom(speed, 1);
  const Eigen::Vector3d o(0.4, -0.2, 1.1);
  const Eigen::VectorXd a0 = comfort.actDeterministic(o), a1 = speed.actDeterministic(o);
  ASSERT_GT((a0 - a1).norm(), 0.05);  // the two ends differ
  ac.setAlpha(0.0);
  EXPECT_LT((ac.actDeterministic(o) - a0).norm(), 1e-9);
  ac.setAlpha(1.0);
  EXPECT_LT((ac.actDeterministic(o) - a1).norm(), 1e-9);
  ac.setAlpha(0.25);
  EXPECT_LT((ac.actDeterministic(o) - (0.75 * a0 + 0.25 * a1)).norm(), 1e-9);  // means inside the bounds

  // Composed as rcbc_blend does (head 1 and the normaliser from the speed end, head 0 folded in
  // from the comfort end), alpha 1 acts as the speed end bit for bit.
  ActorCritic<double> composed(box(3, -10, 10), box(2, -5, 5), blend, rng);
  composed.copyNetworkFrom(speed);
  composed.copyHeadFrom(comfort, 0);
  composed.setAlpha(1.0);
  const auto composed_f = composed.cast<float>();  // as deployed
  const auto speed_f = speed.cast<float>();
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d x;
    for (int k = 0; k < 3; ++k) x[k] = -0.5 + 0.5 * rcbc::nn::standardNormal(rng);
    ASSERT_EQ(composed_f.actDeterministic(x), speed_f.actDeterministic(x)) << "observation " << i;
  }

  // A BC pair at alpha 0 moves head 0 only.
  rcbc::rl::BcBatch<double> bc;
  ac.makeInputs(o, 0.0, bc.inputs);
  bc.actions = Eigen::Vector2d(0.3, -0.3);
  Eigen::VectorXd grad;
  ac.lossAndGradient(nullptr, &bc, rcbc::rl::LossCoefficients{}, grad);
  const int head = ac.actor().head().numParameters();
  EXPECT_GT(grad.head(head).norm(), 0.0);
  EXPECT_EQ(grad.segment(head, head).norm(), 0.0);

  // Round trip keeps the two heads.
  rcbc::nn::Checkpoint cp;
  ac.setAlpha(0.6);
  ac.save(cp);
  const auto loaded = ActorCritic<double>::load(cp);
  EXPECT_TRUE(loaded.config().alpha_blend);
  EXPECT_EQ(loaded.parameters(), ac.parameters());
  EXPECT_EQ(loaded.actDeterministic(o), ac.actDeterministic(o));

  // What does not fit is refused by name.
  ActorCriticConfig conditioned = single;
  conditioned.alpha_conditioned = true;
  ActorCritic<double> takes_alpha(box(3, -10, 10), box(2, -5, 5), conditioned, rng);
  EXPECT_THROW(ac.copyHeadFrom(takes_alpha, 0), std::invalid_argument);
  EXPECT_THROW(ac.copyNetworkFrom(takes_alpha), std::invalid_argument);
  EXPECT_THROW(ac.copyHeadFrom(speed, 2), std::invalid_argument);
  EXPECT_THROW(speed.copyHeadFrom(comfort, 0), std::invalid_argument);
  ActorCriticConfig blend_without_alpha = single;
  blend_without_alpha.alpha_blend = true;
  EXPECT_THROW(ActorCritic<double>(box(3, -10, 10), box(2, -5, 5), blend_without_alpha, rng),
               std::invalid_argument);
}

TEST(ActorCriticTest, TrimmedBcLeavesOutFarPairsOnly) {
  // A BC batch of pairs near the policy mean plus one corrupted pair (its action negated and far
  // away): with trim 3 the loss gradient is exactly the one of the batch with that pair's weight
  // 0, and without trim the corrupted pair pulls the log-std up.
  rcbc::Rng rng(5);
  ActorCriticConfig cfg;
  cfg.hidden_sizes = {8};
  cfg.initial_log_std = -1.0;  // sigma 0.37
  ActorCritic<double> ac(box(2, -10, 10), box(1, -1, 1), cfg, rng);
  const int m = 6;
  rcbc::rl::BcBatch<double> bc = bcBatchAtMean(ac, m, rng);
  const Eigen::MatrixXd mean = bc.actions;
  for (int j = 0; j < m; ++j) bc.actions(0, j) += 0.2 * (j % 2 ? 1 : -1);  // 0.54 sigma away
  bc.actions(0, 3) = mean(0, 3) + 2.0;                                     // 5.4 sigma away
  bc.weights = Eigen::RowVectorXd::Constant(m, 0.5);
  rcbc::rl::LossCoefficients coef;
  Eigen::VectorXd plain, trimmed, reference;
  const auto r_plain = ac.lossAndGradient(nullptr, &bc, coef, plain);
  bc.trim = 3.0;
  const auto r_trim = ac.lossAndGradient(nullptr, &bc, coef, trimmed);
  EXPECT_DOUBLE_EQ(r_trim.bc_trimmed, 1.0 / m);
  EXPECT_EQ(r_plain.bc_trimmed, 0.0);
  EXPECT_DOUBLE_EQ(r_trim.bc_nll, r_plain.bc_nll);  // the report keeps the untrimmed NLL
  bc.trim = 0.0;
  bc.weights[3] = 0.0;
  ac.lossAndGradient(nullptr, &bc, coef, reference);
  EXPECT_LT(relativeError(trimmed, reference), 1e-12);
  const int log_std = ac.logStdOffset();
  EXPECT_LT(plain[log_std], 0.0);    // descent raises log-std to cover the far pair
  EXPECT_GT(trimmed[log_std], 0.0);  // the near pairs alone ask for a narrower Gaussian
}

TEST(ActorCriticTest, BcStdFloorStopsTheGaussianShrinking) {
  // Demonstrated actions close to the mean ask BC for a narrower Gaussian. With the floor above
  // the policy's std, the NLL is the one at the floor and BC passes no gradient to the log-std
  // (the mean's gradient is the floor's); with the floor below the std it changes nothing.
  rcbc::Rng rng(9);
  ActorCriticConfig cfg;
  cfg.hidden_sizes = {8};
  cfg.initial_log_std = -3.0;  // sigma 0.05
  ActorCritic<double> ac(box(2, -10, 10), box(2, -1, 1), cfg, rng);
  const int m = 5;
  rcbc::rl::BcBatch<double> bc = bcBatchAtMean(ac, m, rng);
  for (int j = 0; j < m; ++j) bc.actions(0, j) += 0.01 * (j - 2);
  rcbc::rl::LossCoefficients coef;
  const int log_std = ac.logStdOffset();
  Eigen::VectorXd plain, floored, at_floor;
  const auto r_plain = ac.lossAndGradient(nullptr, &bc, coef, plain);
  EXPECT_GT(plain[log_std], 0.0);  // descent would shrink the std further
  bc.min_log_std = std::log(0.1);
  const auto r_floor = ac.lossAndGradient(nullptr, &bc, coef, floored);
  EXPECT_EQ(floored[log_std], 0.0);
  EXPECT_EQ(floored[log_std + 1], 0.0);
  EXPECT_GT(r_floor.bc_nll, r_plain.bc_nll);
  // Same NLL and mean gradient as a policy whose std sits at the floor without one.
  ActorCritic<double> wide = ac;
  wide.parameters().segment(log_std, 2).setConstant(std::log(0.1));
  bc.min_log_std = -std::numeric_limits<double>::infinity();
  const auto r_wide = wide.lossAndGradient(nullptr, &bc, coef, at_floor);
  EXPECT_NEAR(r_floor.bc_nll, r_wide.bc_nll, 1e-12);
  EXPECT_LT(relativeError(floored.head(log_std), at_floor.head(log_std)), 1e-12);
  // A floor below the policy's std is inert.
  bc.min_log_std = std::log(0.01);
  Eigen::VectorXd low;
  ac.lossAndGradient(nullptr, &bc, coef, low);
  EXPECT_LT(relativeError(low, plain), 1e-15);
}

TEST(ActorCriticTest, ActClipsBoxActionsAndReportsLogProb) {
  rcbc::Rng rng(2);
  ActorCriticConfig cfg;
  cfg.initial_log_std = 1.0;  // wide: samples often exceed the bounds
  ActorCritic<float> ac(box(2, -5, 5), box(1, -0.5, 0.5), cfg, rng);
  Eigen::MatrixXf in;
  ac.makeInputs(Eigen::Vector2d(0.3, -0.1), in);
  Eigen::VectorXd env_action;
  Eigen::VectorXf raw(1);
  int outside = 0;
  for (int i = 0; i < 100; ++i) {
    double lp = 0, v = 0;
    ac.act(in, rng, false, env_action, raw, lp, v);
    EXPECT_LE(std::abs(env_action[0]), 0.5);
    if (std::abs(raw[0]) > 0.5) ++outside;
    Eigen::RowVectorXf check;
    ac.logProbs(in, raw, check);
    EXPECT_NEAR(check[0], lp, 1e-5);
  }
  EXPECT_GT(outside, 10);
  const Eigen::VectorXd det = ac.actDeterministic(Eigen::Vector2d(0.3, -0.1));
  EXPECT_EQ(det.size(), 1);
  EXPECT_THROW(ac.makeInputs(Eigen::Vector3d(0, 0, 0), in), std::invalid_argument);
}

TEST(ActorCriticTest, CheckpointRoundTripAndMismatch) {
  rcbc::Rng rng(4);
  ActorCriticConfig cfg;
  cfg.hidden_sizes = {16, 8};
  cfg.activation = rcbc::nn::Activation::Relu;
  cfg.alpha_conditioned = true;
  ActorCritic<float> ac(box(3, -1, 1), rcbc::envs::Space::discrete(3), cfg, rng);
  ac.setAlpha(0.6);
  ac.normalizer().update(Eigen::Vector3d(1, 2, 3));
  ac.normalizer().update(Eigen::Vector3d(-1, 0, 3.5));
  const std::string path = ::testing::TempDir() + "rcbc_actor_critic.ckpt";
  rcbc::nn::Checkpoint cp;
  ac.save(cp);
  cp.save(path);
  const auto loaded = ActorCritic<float>::loadFile(path);
  EXPECT_EQ(loaded.parameters(), ac.parameters());
  EXPECT_EQ(loaded.normalizer().mean(), ac.normalizer().mean());
  EXPECT_TRUE(loaded.config().alpha_conditioned);
  EXPECT_EQ(loaded.config().hidden_sizes, cfg.hidden_sizes);
  EXPECT_DOUBLE_EQ(loaded.alpha(), 0.6);
  EXPECT_TRUE(loaded.discrete());
  const Eigen::Vector3d o(0.2, 1.0, 3.1);
  EXPECT_EQ(loaded.actDeterministic(o), ac.actDeterministic(o));

  // A parameter tensor of the wrong length: error names the file and the tensor.
  rcbc::nn::Checkpoint bad = rcbc::nn::Checkpoint::load(path);
  bad.addTensor("policy/parameters", Eigen::VectorXd::Zero(5));
  bad.save(path);
  try {
    ActorCritic<float>::load(rcbc::nn::Checkpoint::load(path));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("policy/parameters"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}
