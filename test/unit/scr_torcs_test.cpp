// ScrClient and TorcsEnv against the real TORCS 1.3.7 in console mode, started through
// TorcsLauncher with rcbc's rcbc_scr module (synchronous mode). Skipped, with a message,
// only when the module has not been built (no TORCS headers at configure time).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "rcbc/envs/torcs_env.h"
#include "rcbc/torcs/scr_client.h"
#include "rcbc/torcs/torcs_launcher.h"

using namespace rcbc::torcs;
using rcbc::envs::Step;
using rcbc::envs::TorcsEnv;
using rcbc::envs::TorcsEnvConfig;

namespace {

// A port range of its own per process, so concurrent test runs on the machine do not clash.
int basePort(int offset) { return 20000 + static_cast<int>(::getpid() % 2000) * 10 + offset; }

// Skips the test while the module is missing; returns the launch options otherwise.
bool moduleBuilt(std::string& why) {
  try {
    TorcsLauncher::findModuleDir();
    return true;
  } catch (const TorcsLaunchError& e) {
    why = e.what();
    return false;
  }
}

#define REQUIRE_TORCS_MODULE()                                                                          \
  do {                                                                                                  \
    std::string why;                                                                                    \
    if (!moduleBuilt(why))                                                                              \
      GTEST_SKIP() << "the rcbc_scr TORCS module is not built (configure with RCBC_TORCS_HEADERS, see " \
                      "scripts/fetch_torcs_headers): "                                                  \
                   << why;                                                                              \
  } while (0)

TorcsLaunchOptions options(int port, int laps) {
  TorcsLaunchOptions o;
  o.base_port = port;
  o.laps = laps;
  o.synchronous = true;
  return o;
}

ScrClientConfig clientConfig(int port) {
  ScrClientConfig c;
  c.port = port;
  c.handshake_timeout_s = 30.0;  // TORCS loads the track first
  c.init_retry_interval_s = 0.2;
  c.receive_timeout_s = 10.0;
  return c;
}

// The SCR sample driver's steering rule, with a speed target: enough to go round g-track-1.
ScrAction followAxis(const ScrState& s, double target_speed_mps) {
  ScrAction a;
  a.steering = std::clamp((s.angle_rad - 0.5 * s.track_position) / kScrSteerFullLockRad, -1.0, 1.0);
  a.throttle = s.speed_x_mps < target_speed_mps ? 1.0 : 0.0;
  a.gear = rcbc::torcs::Gearbox::shiftPoint(s.gear, s.engine_rpm);
  return a;
}

Eigen::Vector3d followAxisAction(const ScrState& s, double target_speed_mps) {
  const ScrAction a = followAxis(s, target_speed_mps);
  return {a.steering, a.throttle, a.brake};
}

}  // namespace

TEST(ScrClientWithTorcs, HandshakeTicksAndDriving) {
  REQUIRE_TORCS_MODULE();
  const int port = basePort(1);
  TorcsLauncher launcher(options(port, 5));
  launcher.start();
  ScrClient client(clientConfig(port));
  client.connect();
  ScrState s;
  ASSERT_EQ(client.receive(s), ScrClient::Event::State) << launcher.logTail();
  ASSERT_TRUE(s.has_tick);
  ASSERT_TRUE(s.has_pose);
  const std::uint64_t first_tick = s.tick;
  for (int i = 0; i < 1500; ++i) {  // 30 s of simulated time
    client.sendAction(followAxis(s, 20.0));
    ASSERT_EQ(client.receive(s), ScrClient::Event::State) << "step " << i << "\n" << launcher.logTail();
    ASSERT_EQ(s.tick, first_tick + i + 1) << "synchronous mode: one state per action";
  }
  EXPECT_GT(s.speed_x_mps, 15.0);  // reached near the 20 m/s target
  EXPECT_LT(s.speed_x_mps, 25.0);
  EXPECT_LT(std::fabs(s.track_position), 0.5);
  EXPECT_GT(s.distance_raced_m, 400.0);
  EXPECT_GE(s.gear, 2);
  EXPECT_EQ(client.stats().parse_errors, 0u) << client.stats().last_parse_error;
  EXPECT_EQ(client.stats().stale_drops, 0u);
  EXPECT_EQ(client.stats().timeouts, 0u);
  // Restart: meta 1, ***restart***, handshake again, the race from the grid with tick 1.
  ASSERT_TRUE(client.requestRestart(10.0)) << launcher.logTail();
  client.connect();
  ASSERT_EQ(client.receive(s), ScrClient::Event::State) << launcher.logTail();
  EXPECT_EQ(s.tick, 1u);
  EXPECT_LT(s.distance_raced_m, 1.0);
  EXPECT_LT(s.speed_x_mps, 1.0);
}

TEST(TorcsEnvWithTorcs, DrivesALapRestartsAndRelaunchesAfterTheRaceEnds) {
  REQUIRE_TORCS_MODULE();
  const int port = basePort(2);
  TorcsLauncher launcher(options(port, 2));  // the race (and torcs-bin) ends after 2 laps
  launcher.start();
  TorcsEnvConfig config;
  config.client = clientConfig(port);
  config.max_laps = 1;
  config.max_steps = 20000;
  config.relaunch = [&] { launcher.relaunch(); };
  TorcsEnv env(config);
  rcbc::Rng rng(7);
  Step step;

  // Episode 1: one lap of g-track-1 (about 2.06 km) at 25 m/s ends by the lap limit.
  env.reset(rng, step);
  double episode_return = 0.0;
  int steps = 0;
  while (!step.done()) {
    env.step(followAxisAction(env.state(), 25.0), step);
    episode_return += step.reward;
    ++steps;
  }
  EXPECT_TRUE(step.truncated) << "ended at step " << steps << " trackPos " << env.state().track_position;
  EXPECT_EQ(step.metrics[5], 1.0);  // laps_completed
  const double lap_time = step.metrics[6];
  std::printf("episode 1: %d steps, lap time %.2f s, distance %.1f m, mean reward %.2f m/s\n", steps,
              lap_time, step.metrics[4], episode_return / steps);
  EXPECT_GT(lap_time, 60.0);  // 2.06 km at <= 25 m/s takes >= 82 s; the standing start adds more
  EXPECT_LT(lap_time, 200.0);
  EXPECT_GT(step.metrics[4], 2000.0);       // distance_raced
  EXPECT_GT(episode_return / steps, 15.0);  // mostly near 25 m/s, on the axis, straight
  EXPECT_EQ(env.client().stats().parse_errors, 0u);

  // Episode 2 by restart (meta 1): back on the grid.
  env.reset(rng, step);
  EXPECT_EQ(env.state().tick, 1u);
  EXPECT_LT(step.metrics[4], 1.0);
  EXPECT_EQ(env.relaunches(), 0);
  // Drive off the track on purpose: full left lock at speed.
  int guard = 0;
  while (!step.done() && guard++ < 3000) env.step(Eigen::Vector3d(guard < 200 ? 0.0 : 1.0, 1.0, 0.0), step);
  EXPECT_TRUE(step.terminated);
  EXPECT_GT(std::fabs(env.state().track_position), 1.0);
  std::printf("episode 2: off track after %d steps, trackPos %.3f\n", env.stepsInEpisode(),
              env.state().track_position);

  // Episode 3, in an env that runs its own TORCS (TorcsEnvConfig::launch): no lap limit, so
  // the race's own end (2 laps) comes: ***shutdown***, truncated.
  TorcsEnvConfig own;
  own.client = clientConfig(0);  // host and port come from `launch`
  own.max_laps = 0;
  own.launch = options(basePort(3), 2);
  TorcsEnv env2(own);
  ASSERT_NE(env2.launcher(), nullptr);
  env2.reset(rng, step);
  steps = 0;
  while (!step.done() && steps < 20000) {
    env2.step(followAxisAction(env2.state(), 30.0), step);
    ++steps;
  }
  std::printf("episode 3: %d steps, laps %g, last lap %.2f s, distance %.1f m\n", steps, step.metrics[5],
              step.metrics[6], step.metrics[4]);
  EXPECT_TRUE(step.truncated);
  EXPECT_FALSE(step.terminated);
  EXPECT_EQ(step.metrics[5], 2.0) << "both laps seen before the race ended";
  // The next reset relaunches TORCS through the launcher and starts from the grid.
  EXPECT_EQ(env2.launcher()->launches(), 1);
  env2.reset(rng, step);
  EXPECT_EQ(env2.relaunches(), 1);
  EXPECT_EQ(env2.launcher()->launches(), 2);
  EXPECT_EQ(env2.state().tick, 1u);
}
