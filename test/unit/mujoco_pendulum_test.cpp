// InvertedPendulum-v4 / InvertedDoublePendulum-v4 checked against facts computed here,
// independently of MuJoCo: the cart-pole equations of motion for masses and inertias derived
// from the capsule geometry (density 1000), integrated with a fine RK4; reward formulas
// recomputed from the state; noise bounds; determinism; divergence handling.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include <Eigen/Dense>

#include "rcbc/envs/mujoco_pendulum.h"

// Counts heap allocations so the test can assert step() makes none. (GCC takes free() of
// operator new's memory for a mismatch; here both sides are ours.)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace rcbc::envs {
namespace {

const std::string kSingleXml = std::string(RCBC_SOURCE_DIR) + "/config/mujoco/inverted_pendulum.xml";
const std::string kDoubleXml = std::string(RCBC_SOURCE_DIR) + "/config/mujoco/inverted_double_pendulum.xml";
constexpr double kPi = 3.14159265358979323846;
constexpr double kDensity = 1000.0;  // MuJoCo's default geom density
constexpr double kGravity = 9.81;

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<int>(v.size()));
  int i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

// Solid capsule of radius r and cylinder half-length h: mass and inertia about a transverse
// axis through its centre (cylinder plus two hemispheres moved out by the parallel-axis rule;
// a hemisphere's centre of mass sits 3r/8 from its flat face).
struct Capsule {
  double mass;
  double transverse_inertia;
};
Capsule capsule(double r, double h) {
  const double m_cyl = kDensity * kPi * r * r * 2 * h;
  const double m_hemis = kDensity * 4.0 / 3.0 * kPi * r * r * r;  // both hemispheres
  const double i_cyl = m_cyl * (3 * r * r + 4 * h * h) / 12;
  const double d = h + 3 * r / 8;  // hemisphere centre of mass from the capsule centre
  const double i_hemi_own = 2.0 / 5.0 * r * r - (3 * r / 8) * (3 * r / 8);  // per unit mass, about own COM
  const double i_hemis = m_hemis * (i_hemi_own + d * d);
  return {m_cyl + m_hemis, i_cyl + i_hemis};
}

// Cart (capsule r 0.1, half-length 0.1) with a chain of one or two poles; angles measured from
// the vertical about +y (positive tilts the pole towards +x); joint damping b on every joint.
// Pole k: mass m, inertia I about its COM, COM at distance a from its joint, next joint at L.
// The single pole's COM also leans by `lean` (its axis runs to (0.001, 0, 0.6)).
struct CartPoles {
  double cart_mass;
  int poles;
  double m[2], inertia[2], a[2], length[2];
  double lean = 0;
  double damping = 0;
  double gear = 0;
  double gravity_x = 0;

  // State s = (x, q1[, q2], xdot, w1[, w2]) in joint coordinates (q2 relative to pole 1).
  Eigen::VectorXd derivative(const Eigen::VectorXd& s, double ctrl) const {
    const int n = poles + 1;
    Eigen::VectorXd ds(2 * n);
    ds.head(n) = s.tail(n);
    const double force = gear * ctrl;
    const double xd = s[n];
    if (poles == 1) {
      const double phi = s[1] + lean, w = s[n + 1];
      const double A = m[0] * a[0], J = inertia[0] + m[0] * a[0] * a[0];
      const double M = cart_mass + m[0];
      Eigen::Matrix2d mass;
      mass << M, A * std::cos(phi), A * std::cos(phi), J;
      Eigen::Vector2d rhs(force - damping * xd + A * std::sin(phi) * w * w,
                          A * kGravity * std::sin(phi) - damping * w);
      ds.tail(2) = mass.lu().solve(rhs);
      return ds;
    }
    // Two poles: solve in absolute angles p1 = q1, p2 = q1 + q2, then map back.
    const double p1 = s[1], p2 = s[1] + s[2], w1 = s[4], w2 = s[4] + s[5];
    const double A1 = m[0] * a[0] + m[1] * length[0], A2 = m[1] * a[1];
    const double J1 = inertia[0] + m[0] * a[0] * a[0] + m[1] * length[0] * length[0];
    const double J2 = inertia[1] + m[1] * a[1] * a[1];
    const double B = m[1] * length[0] * a[1];
    const double M = cart_mass + m[0] + m[1];
    const double c1 = std::cos(p1), s1 = std::sin(p1), c2 = std::cos(p2), s2 = std::sin(p2);
    const double c12 = std::cos(p1 - p2), s12 = std::sin(p1 - p2);
    // Generalised forces of the joint damping (-b q1dot, -b q2dot) in absolute angles.
    const double tau1 = -damping * s[4] + damping * s[5], tau2 = -damping * s[5];
    Eigen::Matrix3d mass;
    mass << M, A1 * c1, A2 * c2, A1 * c1, J1, B * c12, A2 * c2, B * c12, J2;
    Eigen::Vector3d rhs(force - damping * xd + M * gravity_x + A1 * s1 * w1 * w1 + A2 * s2 * w2 * w2,
                        tau1 + gravity_x * A1 * c1 - B * s12 * w2 * w2 + A1 * kGravity * s1,
                        tau2 + gravity_x * A2 * c2 + B * s12 * w1 * w1 + A2 * kGravity * s2);
    const Eigen::Vector3d acc = mass.lu().solve(rhs);
    ds[3] = acc[0];
    ds[4] = acc[1];
    ds[5] = acc[2] - acc[1];
    return ds;
  }

  Eigen::VectorXd integrate(Eigen::VectorXd s, double ctrl, double duration, int substeps) const {
    const double h = duration / substeps;
    for (int i = 0; i < substeps; ++i) {
      const Eigen::VectorXd k1 = derivative(s, ctrl);
      const Eigen::VectorXd k2 = derivative(s + 0.5 * h * k1, ctrl);
      const Eigen::VectorXd k3 = derivative(s + 0.5 * h * k2, ctrl);
      const Eigen::VectorXd k4 = derivative(s + h * k3, ctrl);
      s += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return s;
  }
};

CartPoles singleCartPole() {
  const Capsule cart = capsule(0.1, 0.1);
  const double half = std::hypot(0.001, 0.6) / 2;
  const Capsule pole = capsule(0.049, half);
  CartPoles c{cart.mass, 1, {pole.mass, 0}, {pole.transverse_inertia, 0}, {half, 0}, {2 * half, 0}};
  c.lean = std::atan2(0.001, 0.6);
  c.damping = 1.0;
  c.gear = 100;
  return c;
}

CartPoles doubleCartPole() {
  const Capsule cart = capsule(0.1, 0.1);
  const Capsule pole = capsule(0.045, 0.3);
  CartPoles c{
      cart.mass,  2,         {pole.mass, pole.mass}, {pole.transverse_inertia, pole.transverse_inertia},
      {0.3, 0.3}, {0.6, 0.6}};
  c.damping = 0.05;
  c.gear = 500;
  c.gravity_x = 1e-5;
  return c;
}

// Height of the double pendulum's tip (joint coordinates).
Eigen::Vector2d tipFromState(double x, double q1, double q2) {
  return {x + 0.6 * std::sin(q1) + 0.6 * std::sin(q1 + q2), 0.6 * std::cos(q1) + 0.6 * std::cos(q1 + q2)};
}

// ------------------------------------------------------------------------------------------
TEST(MujocoPendulum, SpacesAndLayout) {
  InvertedPendulumEnv single(kSingleXml);
  EXPECT_EQ(single.name(), "InvertedPendulum-v4");
  EXPECT_EQ(single.observationSpace().size, 4);
  EXPECT_TRUE(std::isinf(single.observationSpace().low[0]));
  const Space a1 = single.actionSpace();
  ASSERT_EQ(a1.size, 1);
  EXPECT_EQ(a1.kind, Space::Kind::Box);
  EXPECT_DOUBLE_EQ(a1.low[0], -3.0);
  EXPECT_DOUBLE_EQ(a1.high[0], 3.0);
  EXPECT_DOUBLE_EQ(single.dt(), 0.04);
  EXPECT_EQ(single.frameSkip(), 2);
  EXPECT_EQ(single.maxEpisodeSteps(), 1000);
  EXPECT_EQ(single.metricNames(), (std::vector<std::string>{"cart_x", "distance_to_target"}));
  EXPECT_DOUBLE_EQ(single.targetX(), 0.5);

  InvertedDoublePendulumEnv dbl(kDoubleXml);
  EXPECT_EQ(dbl.name(), "InvertedDoublePendulum-v4");
  EXPECT_EQ(dbl.observationSpace().size, 11);
  EXPECT_DOUBLE_EQ(dbl.actionSpace().low[0], -1.0);
  EXPECT_DOUBLE_EQ(dbl.actionSpace().high[0], 1.0);
  EXPECT_DOUBLE_EQ(dbl.dt(), 0.05);
  EXPECT_EQ(dbl.frameSkip(), 5);
  EXPECT_DOUBLE_EQ(dbl.targetX(), 0.3);

  // Single: obs = (qpos, qvel) of the state set.
  Step s;
  single.resetToState(vec({0.2, -0.1}), vec({0.3, 0.4}), s);
  EXPECT_EQ(s.observation, vec({0.2, -0.1, 0.3, 0.4}));
  EXPECT_FALSE(s.done());
  ASSERT_EQ(s.metrics.size(), 2u);
  EXPECT_DOUBLE_EQ(s.metrics[0], 0.2);
  EXPECT_DOUBLE_EQ(s.metrics[1], 0.3);

  // Double: x, sin q1, sin q2, cos q1, cos q2, qvel clipped to +-10, constraint forces.
  dbl.resetToState(vec({0.2, 0.3, -0.4}), vec({20.0, -1.0, -12.0}), s);
  ASSERT_EQ(s.observation.size(), 11);
  const Eigen::VectorXd expected_head =
      vec({0.2, std::sin(0.3), std::sin(-0.4), std::cos(0.3), std::cos(-0.4), 10.0, -1.0, -10.0});
  EXPECT_LT((s.observation.head(8) - expected_head).cwiseAbs().maxCoeff(), 1e-15);
  // Away from the slider limit (margin 0.01) nothing constrains the joints.
  EXPECT_EQ(s.observation.tail(3), Eigen::Vector3d::Zero().eval());
  EXPECT_NEAR(s.metrics[1], 0.1, 1e-15);

  // Within the limit margin and moving into it, the limit pushes the cart back (bounded by
  // the clip).
  dbl.resetToState(vec({0.995, 0.0, 0.0}), vec({2.0, 0.0, 0.0}), s);
  EXPECT_LT(s.observation[8], 0.0);
  EXPECT_GE(s.observation[8], -10.0);
}

TEST(MujocoPendulum, SingleFreeFallTerminatesWhenPhysicsPredicts) {
  InvertedPendulumEnv env(kSingleXml);
  const CartPoles physics = singleCartPole();
  const double theta0 = 0.02;
  Eigen::VectorXd predicted(4);
  predicted << 0, theta0, 0, 0;

  // Predicted termination: first env step whose angle exceeds 0.2 rad.
  int predicted_end = -1;
  double max_angle_error = 0;
  Step s;
  env.resetToState(vec({0, theta0}), vec({0, 0}), s);
  int steps = 0;
  double ret = 0;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  while (!s.done() && steps < 200) {
    env.step(zero, s);
    ++steps;
    ret += s.reward;
    predicted = physics.integrate(predicted, 0.0, env.dt(), 400);
    if (predicted_end < 0 && std::abs(predicted[1]) > 0.2) predicted_end = steps;
    max_angle_error = std::max(max_angle_error, std::abs(s.observation[1] - predicted[1]));
  }
  ASSERT_GT(predicted_end, 5);
  EXPECT_TRUE(s.terminated);
  EXPECT_FALSE(s.truncated);
  EXPECT_NEAR(steps, predicted_end, 1);
  EXPECT_DOUBLE_EQ(ret, steps);  // +1 per step, the terminating one included
  // The whole fall follows the independent integration (MuJoCo's RK4 at 0.02 s is accurate).
  EXPECT_LT(max_angle_error, 1e-3);
  std::printf("single free fall from %.2f rad: env ends at step %d, predicted %d, max angle error %.2e\n",
              theta0, steps, predicted_end, max_angle_error);

  // The pole falls to +x and the cart recoils to -x (momentum along the rail).
  EXPECT_GT(s.observation[1], 0.2);
  EXPECT_LT(s.observation[0], 0.0);
}

TEST(MujocoPendulum, DoubleFreeFallTerminatesWhenPhysicsPredicts) {
  InvertedDoublePendulumEnv env(kDoubleXml);
  const CartPoles physics = doubleCartPole();
  Eigen::VectorXd predicted = Eigen::VectorXd::Zero(6);
  predicted[1] = 0.05;
  predicted[2] = -0.02;

  Step s;
  env.resetToState(predicted.head(3), predicted.tail(3), s);
  int steps = 0, predicted_end = -1;
  double max_q_error = 0;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  while (!s.done() && steps < 200) {
    env.step(zero, s);
    ++steps;
    predicted = physics.integrate(predicted, 0.0, env.dt(), 500);
    if (predicted_end < 0 && tipFromState(predicted[0], predicted[1], predicted[2]).y() <= 1.0) {
      predicted_end = steps;
    }
    max_q_error = std::max(max_q_error, (env.qpos() - predicted.head(3)).cwiseAbs().maxCoeff());
  }
  ASSERT_GT(predicted_end, 5);
  EXPECT_TRUE(s.terminated);
  EXPECT_NEAR(steps, predicted_end, 1);
  EXPECT_LT(max_q_error, 1e-3);
  std::printf("double free fall: env ends at step %d, predicted %d, max qpos error %.2e\n", steps,
              predicted_end, max_q_error);
}

TEST(MujocoPendulum, SingleReturnCountsStepsAliveAndTruncatesAt1000) {
  InvertedPendulumEnv env(kSingleXml);
  Rng rng(7);
  Step s;
  // Random actions: the return is the episode length.
  std::uniform_real_distribution<double> u(-3, 3);
  for (int episode = 0; episode < 20; ++episode) {
    env.reset(rng, s);
    double ret = 0;
    int steps = 0;
    while (!s.done()) {
      env.step(vec({u(rng)}), s);
      ret += s.reward;
      ++steps;
      EXPECT_EQ(env.elapsedSteps(), steps);
    }
    EXPECT_TRUE(s.terminated);
    EXPECT_GT(std::abs(s.observation[1]), 0.2);
    EXPECT_DOUBLE_EQ(ret, steps);
  }
  // A state-feedback controller holds the pole: 1000 steps, truncated not terminated.
  env.reset(rng, s);
  double ret = 0;
  int steps = 0;
  while (!s.done()) {
    const Eigen::VectorXd& o = s.observation;
    env.step(vec({1.0 * o[0] + 20.0 * o[1] + 1.0 * o[2] + 3.0 * o[3]}), s);
    ret += s.reward;
    ++steps;
  }
  EXPECT_EQ(steps, 1000);
  EXPECT_TRUE(s.truncated);
  EXPECT_FALSE(s.terminated);
  EXPECT_DOUBLE_EQ(ret, 1000.0);
  EXPECT_THROW(env.step(vec({0.0}), s), std::logic_error);  // the episode is over
}

TEST(MujocoPendulum, DoubleRewardMatchesTipRecomputedFromState) {
  InvertedDoublePendulumEnv env(kDoubleXml);
  Rng rng(11);
  Step s;
  std::uniform_real_distribution<double> u(-1, 1);
  double max_error = 0, env_return = 0, recomputed_return = 0;
  int episodes_terminated_by_tip = 0;
  for (int episode = 0; episode < 30; ++episode) {
    env.reset(rng, s);
    while (!s.done()) {
      env.step(vec({u(rng)}), s);
      const Eigen::VectorXd q = env.qpos(), v = env.qvel();
      const Eigen::Vector2d tip = tipFromState(q[0], q[1], q[2]);
      const double r = 10 - 0.01 * tip.x() * tip.x() - (tip.y() - 2) * (tip.y() - 2) - 1e-3 * v[1] * v[1] -
                       5e-3 * v[2] * v[2];
      max_error = std::max(max_error, std::abs(r - s.reward));
      env_return += s.reward;
      recomputed_return += r;
      if (s.terminated) {
        // v4 pays the alive bonus on the terminating step as well.
        EXPECT_GT(s.reward, 10 - 0.01 * 4 - 1.21 - 1e-3 * 100 - 5e-3 * 100 - 0.1);
        if (tip.y() <= 1.0 + 0.02) ++episodes_terminated_by_tip;
      }
    }
  }
  // gymnasium reads the tip from data.site_xpos, which mj_step's RK4 leaves at its last stage
  // (within about h^2 * acceleration of the final state): a small, bounded difference.
  EXPECT_LT(max_error, 1e-3);
  EXPECT_NEAR(env_return / recomputed_return, 1.0, 1e-5);
  EXPECT_EQ(episodes_terminated_by_tip, 30);
  std::printf("double reward: max |env - recomputed| per step %.2e, returns %.3f vs %.3f\n", max_error,
              env_return, recomputed_return);
}

// Discrete-time LQR gain for the independent model linearised about the upright state over one
// env step (zero-order hold), by finite differences and Riccati iteration.
Eigen::RowVectorXd lqrGain(const CartPoles& physics, double dt, const Eigen::VectorXd& q_diag, double r) {
  const int n = static_cast<int>(q_diag.size());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd B(n);
  const double eps = 1e-6;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd e = zero;
    e[i] = eps;
    A.col(i) = (physics.integrate(e, 0, dt, 50) - physics.integrate(-e, 0, dt, 50)) / (2 * eps);
  }
  B = (physics.integrate(zero, eps, dt, 50) - physics.integrate(zero, -eps, dt, 50)) / (2 * eps);
  const Eigen::MatrixXd Q = q_diag.asDiagonal();
  Eigen::MatrixXd P = Q;
  Eigen::RowVectorXd K(n);
  for (int it = 0; it < 5000; ++it) {
    K = (B.transpose() * P * A) / (r + B.dot(P * B));
    P = Q + A.transpose() * P * (A - B * K);
  }
  return K;
}

TEST(MujocoPendulum, DoubleHeldUprightByLqrEarnsNearMaximumReturn) {
  // A controller designed on the independent model only works on the env if the two agree.
  const CartPoles physics = doubleCartPole();
  InvertedDoublePendulumEnv env(kDoubleXml);
  Eigen::VectorXd q(6);
  q << 1, 10, 10, 0.1, 0.1, 0.1;
  const Eigen::RowVectorXd K = lqrGain(physics, env.dt(), q, 1.0);
  Rng rng(21);
  Step s;
  for (int episode = 0; episode < 3; ++episode) {
    env.reset(rng, s);
    double ret = 0, recomputed = 0;
    int steps = 0;
    while (!s.done()) {
      Eigen::VectorXd state(6);
      state << env.qpos(), env.qvel();
      env.step(vec({-(K * state)(0)}), s);
      ret += s.reward;
      const Eigen::VectorXd qp = env.qpos(), v = env.qvel();
      const Eigen::Vector2d tip = tipFromState(qp[0], qp[1], qp[2]);
      recomputed += 10 - 0.01 * tip.x() * tip.x() - (tip.y() - 2) * (tip.y() - 2) - 1e-3 * v[1] * v[1] -
                    5e-3 * v[2] * v[2];
      ++steps;
    }
    EXPECT_EQ(steps, 1000);
    EXPECT_TRUE(s.truncated);
    EXPECT_FALSE(s.terminated);
    // Upright, every step earns 10 - (1.2 - 2)^2 = 9.36 less small penalties.
    EXPECT_GT(ret, 9300);
    EXPECT_LE(ret, 9360);
    EXPECT_NEAR(ret, recomputed, 1e-6 * ret);
    std::printf("double LQR episode %d: return %.2f over %d steps, final x %.4f\n", episode, ret, steps,
                s.observation[0]);
  }
}

TEST(MujocoPendulum, ResetNoiseBounds) {
  InvertedPendulumEnv single(kSingleXml);
  InvertedDoublePendulumEnv dbl(kDoubleXml);
  Rng rng(3);
  Step s;
  const int n = 4000;
  Eigen::Vector4d lo = Eigen::Vector4d::Constant(1), hi = Eigen::Vector4d::Constant(-1);
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();
  for (int i = 0; i < n; ++i) {
    single.reset(rng, s);
    lo = lo.cwiseMin(s.observation);
    hi = hi.cwiseMax(s.observation);
    mean += s.observation / n;
  }
  EXPECT_GE(lo.minCoeff(), -0.01);
  EXPECT_LE(hi.maxCoeff(), 0.01);
  EXPECT_LT(lo.maxCoeff(), -0.0098);  // every coordinate spreads over the whole interval
  EXPECT_GT(hi.minCoeff(), 0.0098);
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 0.0006);  // 4 sigma of the mean of U(+-0.01)

  Eigen::Vector3d qlo = Eigen::Vector3d::Constant(1), qhi = Eigen::Vector3d::Constant(-1);
  Eigen::Vector3d vsum = Eigen::Vector3d::Zero(), vsq = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    dbl.reset(rng, s);
    const Eigen::VectorXd q = dbl.qpos(), v = dbl.qvel();
    qlo = qlo.cwiseMin(q);
    qhi = qhi.cwiseMax(q);
    vsum += v;
    vsq += v.cwiseProduct(v);
    EXPECT_NEAR(s.observation[1], std::sin(q[1]), 1e-15);
    EXPECT_NEAR(s.observation[4], std::cos(q[2]), 1e-15);
  }
  EXPECT_GE(qlo.minCoeff(), -0.1);
  EXPECT_LE(qhi.maxCoeff(), 0.1);
  EXPECT_LT(qlo.maxCoeff(), -0.098);
  EXPECT_GT(qhi.minCoeff(), 0.098);
  const Eigen::Vector3d vmean = vsum / n;
  const Eigen::Vector3d vstd = (vsq / n - vmean.cwiseProduct(vmean)).cwiseSqrt();
  EXPECT_LT(vmean.cwiseAbs().maxCoeff(), 0.0065);  // 4 sigma: 4 * 0.1 / sqrt(4000)
  EXPECT_GT(vstd.minCoeff(), 0.095);
  EXPECT_LT(vstd.maxCoeff(), 0.105);
}

template <class E>
std::vector<double> rollout(E& env, std::uint64_t seed, int episodes) {
  Rng rng(seed);
  Step s;
  std::vector<double> trace;
  const Space a = env.actionSpace();
  std::uniform_real_distribution<double> u(a.low[0], a.high[0]);
  for (int e = 0; e < episodes; ++e) {
    env.reset(rng, s);
    while (!s.done()) {
      env.step(vec({u(rng)}), s);
      trace.insert(trace.end(), s.observation.data(), s.observation.data() + s.observation.size());
      trace.push_back(s.reward);
    }
  }
  return trace;
}

TEST(MujocoPendulum, SameSeedSameTrajectory) {
  InvertedPendulumEnv a(kSingleXml), b(kSingleXml);
  EXPECT_EQ(rollout(a, 42, 5), rollout(b, 42, 5));
  EXPECT_NE(rollout(a, 42, 5), rollout(b, 43, 5));

  // Two envs sharing one model are as independent as two loaded separately.
  auto model = MujocoModel::load(kDoubleXml);
  InvertedDoublePendulumEnv c(model), d(model), e(kDoubleXml);
  const std::vector<double> reference = rollout(e, 5, 5);
  std::vector<double> from_c, from_d;
  std::thread tc([&] { from_c = rollout(c, 5, 5); });
  std::thread td([&] { from_d = rollout(d, 5, 5); });
  tc.join();
  td.join();
  EXPECT_EQ(from_c, reference);
  EXPECT_EQ(from_d, reference);
}

// Drives the double pendulum's cart into the slider limit from a state next to it; returns the
// observations and how many steps had a constraint force.
std::vector<double> pushIntoLimit(InvertedDoublePendulumEnv& env, double x0, int& limit_steps) {
  Step s;
  env.resetToState(vec({x0, 0.02, -0.01}), vec({2.0 * x0, 0.0, 0.0}), s);
  std::vector<double> trace;
  while (!s.done()) {
    env.step(vec({x0 > 0 ? 1.0 : -1.0}), s);
    if (s.observation[8] != 0.0) ++limit_steps;
    trace.insert(trace.end(), s.observation.data(), s.observation.data() + s.observation.size());
  }
  return trace;
}

TEST(MujocoPendulum, FreshAndReusedEnvsAgree) {
  // reset() restores only the inputs of MuJoCo's step (not the whole mjData): an env with a
  // history, including slider-limit hits whose solver warm start carries over between steps,
  // must continue exactly like a fresh one.
  InvertedDoublePendulumEnv used(kDoubleXml);
  int limit_steps = 0;
  rollout(used, 77, 10);
  for (double x0 : {0.9, -0.95, 0.97}) pushIntoLimit(used, x0, limit_steps);
  ASSERT_GT(limit_steps, 3);
  for (double x0 : {0.995, -0.993, 0.93}) {  // the first two start inside the limit margin
    InvertedDoublePendulumEnv fresh(kDoubleXml);
    int fresh_limit_steps = 0;
    EXPECT_EQ(pushIntoLimit(used, x0, limit_steps), pushIntoLimit(fresh, x0, fresh_limit_steps));
    EXPECT_GT(fresh_limit_steps, 0);
  }
  for (std::uint64_t seed : {100, 101, 102}) {
    InvertedDoublePendulumEnv fresh(kDoubleXml);
    EXPECT_EQ(rollout(used, seed, 3), rollout(fresh, seed, 3));
  }
}

TEST(MujocoPendulum, ActionIsClippedToCtrlRange) {
  InvertedDoublePendulumEnv a(kDoubleXml), b(kDoubleXml);
  Rng ra(1), rb(1);
  Step sa, sb;
  a.reset(ra, sa);
  b.reset(rb, sb);
  a.step(vec({100.0}), sa);
  b.step(vec({1.0}), sb);
  EXPECT_EQ(sa.observation, sb.observation);
  a.step(vec({-7.0}), sa);
  b.step(vec({-1.0}), sb);
  EXPECT_EQ(sa.observation, sb.observation);
}

TEST(MujocoPendulum, StepDoesNotAllocate) {
  InvertedPendulumEnv single(kSingleXml);
  InvertedDoublePendulumEnv dbl(kDoubleXml);
  Rng rng(9);
  Step s1, s2;
  single.reset(rng, s1);
  dbl.reset(rng, s2);
  const Eigen::VectorXd action = vec({0.01});
  const long before = g_allocations.load();
  for (int i = 0; i < 5 && !s1.done() && !s2.done(); ++i) {
    single.step(action, s1);
    dbl.step(action, s2);
  }
  EXPECT_EQ(g_allocations.load(), before);
}

TEST(MujocoPendulum, TargetOnlyInMetrics) {
  InvertedPendulumEnv near(kSingleXml, 0.5), far(kSingleXml, -0.7);
  Rng r1(4), r2(4);
  Step a, b;
  near.reset(r1, a);
  far.reset(r2, b);
  for (int i = 0; i < 10 && !a.done(); ++i) {
    near.step(vec({0.5}), a);
    far.step(vec({0.5}), b);
    EXPECT_EQ(a.observation, b.observation);
    EXPECT_EQ(a.reward, b.reward);
    EXPECT_DOUBLE_EQ(a.metrics[0], a.observation[0]);
    EXPECT_DOUBLE_EQ(a.metrics[1], std::abs(a.observation[0] - 0.5));
    EXPECT_DOUBLE_EQ(b.metrics[1], std::abs(b.observation[0] + 0.7));
  }
}

TEST(MujocoPendulum, InjectedBlowUpIsDetectedAndCounted) {
  InvertedPendulumEnv env(kSingleXml);
  Rng rng(2);
  Step s;
  const long warnings_before = mujocoWarningCount();
  for (int round = 1; round <= 2; ++round) {  // twice: MuJoCo resets its own counter each time
    testing::internal::CaptureStdout();
    env.resetToState(vec({0.0, 0.01}), vec({0.0, 1e11}), s);  // beyond mjMAXVAL
    env.step(vec({0.0}), s);
    EXPECT_EQ(testing::internal::GetCapturedStdout(), "");  // MuJoCo's warning print is muted
    EXPECT_TRUE(s.diverged);
    EXPECT_TRUE(s.terminated);
    EXPECT_EQ(env.divergenceCount(), round);
    // A healthy episode afterwards is not flagged.
    env.reset(rng, s);
    env.step(vec({0.0}), s);
    EXPECT_FALSE(s.diverged);
    EXPECT_EQ(env.divergenceCount(), round);
  }
  EXPECT_GE(mujocoWarningCount(), warnings_before + 2);
}

TEST(MujocoPendulum, UnstableIntegrationIsDetected) {
  // Damping 1e5 with a 0.02 s explicit RK4 step is far outside RK4's stability region: the
  // velocities grow by orders of magnitude per step until MuJoCo resets the data.
  std::ifstream in(kSingleXml);
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "damping=\"1\"";
  ASSERT_NE(xml.find(from), std::string::npos);
  xml.replace(xml.find(from), from.size(), "damping=\"100000\"");
  const auto path = std::filesystem::temp_directory_path() / "rcbc_unstable_pendulum.xml";
  std::ofstream(path) << xml;
  InvertedPendulumEnv env(path.string());
  Rng rng(5);
  Step s;
  env.reset(rng, s);
  int steps = 0;
  while (!s.done()) {
    env.step(vec({0.0}), s);
    ++steps;
  }
  EXPECT_TRUE(s.diverged);
  EXPECT_TRUE(s.terminated);
  EXPECT_LT(steps, 10);
  EXPECT_EQ(env.divergenceCount(), 1);
  std::filesystem::remove(path);
}

TEST(MujocoPendulum, BadInputIsAClearError) {
  InvertedPendulumEnv env(kSingleXml);
  Rng rng(1);
  Step s;
  EXPECT_THROW(env.step(vec({0.0}), s), std::logic_error);  // no episode yet
  env.reset(rng, s);
  for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    try {
      env.step(vec({bad}), s);
      ADD_FAILURE() << "no throw for " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("InvertedPendulum-v4"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(env.step(vec({0.0, 0.0}), s), std::invalid_argument);
  EXPECT_THROW(env.resetToState(vec({0.0}), vec({0.0, 0.0}), s), std::invalid_argument);

  try {
    InvertedPendulumEnv missing("/nonexistent/pendulum.xml");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/pendulum.xml"), std::string::npos) << e.what();
  }
  const auto path = std::filesystem::temp_directory_path() / "rcbc_broken_pendulum.xml";
  std::ofstream(path) << "<mujoco><worldbody><body><joint type=\"bogus\"/></body></worldbody></mujoco>";
  try {
    InvertedPendulumEnv broken(path.string());
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bogus"), std::string::npos) << e.what();  // MuJoCo's message
  }
  std::filesystem::remove(path);
  // A valid file for the other pendulum does not fit.
  EXPECT_THROW(InvertedDoublePendulumEnv wrong(kSingleXml), std::runtime_error);
  EXPECT_THROW(InvertedPendulumEnv wrong(kDoubleXml), std::runtime_error);
}

TEST(MujocoPendulum, DefaultModelPathFindsShippedModels) {
  EXPECT_TRUE(std::filesystem::exists(mujocoModelPath("inverted_pendulum.xml")))
      << mujocoModelPath("inverted_pendulum.xml");
  InvertedPendulumEnv a;
  InvertedDoublePendulumEnv b;
  EXPECT_EQ(std::filesystem::canonical(a.model().path()), std::filesystem::canonical(kSingleXml));
}

}  // namespace
}  // namespace rcbc::envs
