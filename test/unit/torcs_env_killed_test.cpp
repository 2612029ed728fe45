// A training run on TORCS survives `kill -9` of torcs-bin: TorcsEnv notices the death within a
// step, ends the episode (truncated, counted), relaunches TORCS at the next reset, and the
// trainer goes on with its demonstrations untouched (real TORCS in console mode).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>

#include "rcbc/common/loopback_port.h"
#include "rcbc/data/demonstration_dataset.h"
#include "rcbc/envs/torcs_env.h"
#include "rcbc/rl/trainer.h"

using rcbc::envs::Space;
using rcbc::envs::Step;
using rcbc::envs::TorcsEnv;
using rcbc::envs::TorcsEnvConfig;

namespace {

// A free port of this test's range (3301-3399), starting from one that depends on the pid so
// concurrent runs rarely probe the same one.
int freePort() {
  for (int i = 0; i < 99; ++i) {
    const int port = 3301 + static_cast<int>((::getpid() + i) % 99);
    if (rcbc::loopbackPortFree(port, SOCK_DGRAM)) return port;
  }
  return -1;
}

bool haveTorcs() {
  if (::access("/usr/lib/x86_64-linux-gnu/torcs/torcs-bin", X_OK) != 0) return false;
  try {
    rcbc::torcs::TorcsLauncher::findModuleDir();
    return true;
  } catch (const rcbc::torcs::TorcsLaunchError&) {
#ifdef RCBC_TORCS_MODULE_BUILD_DIR
    return true;  // the module is part of this build: its absence is a failure, not a skip
#else
    return false;
#endif
  }
}

// Forwards to a TorcsEnv and kills its torcs-bin (SIGKILL) just before the `kill_at`-th step,
// as an operator's `kill -9` would: the step then waits for a state that never comes.
class KillingEnv : public rcbc::envs::Env {
 public:
  KillingEnv(TorcsEnv& env, long long kill_at) : env_(env), kill_at_(kill_at) {}
  Space observationSpace() const override { return env_.observationSpace(); }
  Space actionSpace() const override { return env_.actionSpace(); }
  std::vector<std::string> metricNames() const override { return env_.metricNames(); }
  void reset(rcbc::Rng& rng, Step& step) override { env_.reset(rng, step); }
  void step(const Eigen::VectorXd& action, Step& step) override {
    if (++steps_ == kill_at_) {
      killed_pid_ = env_.launcher()->pid();
      ::kill(killed_pid_, SIGKILL);
    }
    env_.step(action, step);
    if (steps_ == kill_at_) killed_step_truncated_ = step.truncated && !step.terminated;
  }
  std::string name() const override { return env_.name(); }

  pid_t killed_pid_ = -1;
  bool killed_step_truncated_ = false;

 private:
  TorcsEnv& env_;
  long long kill_at_;
  long long steps_ = 0;
};

}  // namespace

TEST(TorcsEnvKilled, TrainingSurvivesKillNineOfTorcs) {
  if (!haveTorcs()) GTEST_SKIP() << "TORCS or the rcbc_scr module is not available (scripts/setup)";
  const int port = freePort();
  ASSERT_GT(port, 0) << "no free UDP port in 3301-3399";
  TorcsEnvConfig config;
  rcbc::torcs::TorcsLaunchOptions launch;
  launch.base_port = port;
  launch.laps = 20;
  config.launch = launch;
  config.max_steps = 200;  // short episodes: several per iteration
  TorcsEnv torcs(config);
  KillingEnv env(torcs, 700);  // in the second iteration (512 steps each)

  // A small demonstration set (straight driving, the observation of a car at rest).
  rcbc::data::DemonstrationDataset demos(rcbc::envs::kTorcsObservationSize, rcbc::envs::kTorcsActionSize);
  for (int i = 0; i < 100; ++i) {
    Eigen::VectorXd obs = Eigen::VectorXd::Zero(rcbc::envs::kTorcsObservationSize);
    obs.segment(1, 19).setConstant(0.25);
    obs[21] = 0.001 * i;
    demos.add(obs, Eigen::Vector3d(0.0, 0.6, 0.0), 0.0, i == 99);
  }
  const Eigen::MatrixXd demo_obs = demos.observations();
  const Eigen::MatrixXd demo_act = demos.actions();

  rcbc::rl::TrainerConfig tc;
  tc.algorithm = "rcbc";
  tc.seed = 3;
  tc.ppo.steps_per_iteration = 512;
  tc.ppo.epochs = 2;
  tc.rcbc.r_max = 1000.0;
  rcbc::rl::Trainer trainer(env, tc, &demos);

  int episodes = 0;
  for (int it = 0; it < 4; ++it) {
    const auto t0 = std::chrono::steady_clock::now();
    const rcbc::rl::IterationStats s = trainer.iterate();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    episodes += s.episodes;
    std::printf(
        "iteration %d: %d episodes, %lld env steps, %.2f s, TORCS relaunches %d, server failures %d\n",
        s.iteration, s.episodes, s.env_steps, seconds, torcs.relaunches(), torcs.serverFailures());
    EXPECT_TRUE(std::isfinite(s.bc_loss)) << "iteration " << s.iteration;
  }
  ASSERT_GT(env.killed_pid_, 0) << "the kill never happened";
  EXPECT_TRUE(env.killed_step_truncated_)
      << "the step during which TORCS died did not end the episode as truncated";
  EXPECT_EQ(torcs.serverFailures(), 1);
  EXPECT_EQ(torcs.lostSteps(), 1);
  EXPECT_EQ(torcs.relaunches(), 1);
  EXPECT_NE(torcs.launcher()->pid(), env.killed_pid_);
  EXPECT_TRUE(torcs.launcher()->isRunning());
  EXPECT_EQ(::kill(env.killed_pid_, 0), -1) << "the killed torcs-bin is still there (not reaped)";
  EXPECT_EQ(trainer.envSteps(), 4 * 512);
  // 2048 steps of at most 200 per episode: at least 10 finished episodes, the cut one among them.
  EXPECT_GE(episodes, 10);
  // The demonstrations are exactly what they were.
  EXPECT_EQ(demos.size(), 100);
  EXPECT_EQ(Eigen::MatrixXd(demos.observations()), demo_obs);
  EXPECT_EQ(Eigen::MatrixXd(demos.actions()), demo_act);
  // And the relaunched TORCS drives a full episode.
  rcbc::Rng rng(1);
  Step step;
  torcs.reset(rng, step);
  int n = 0;
  do {
    torcs.step(Eigen::Vector3d(0.0, 0.5, 0.0), step);
    ++n;
  } while (!step.done());
  EXPECT_GT(n, 50);
  EXPECT_EQ(torcs.serverFailures(), 1);
}
