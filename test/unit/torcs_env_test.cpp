// TorcsEnv's observation, action handling, reward, episode ends and resets, driven by a
// scripted SCR server on loopback (exact values the real TORCS cannot be made to produce on
// demand). The run against real TORCS is in scr_torcs_test.cpp.
#include "rcbc/envs/torcs_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <vector>

#include "scr_loopback_server.h"

using namespace rcbc::torcs;
using rcbc::envs::Step;
using rcbc::envs::TorcsEnv;
using rcbc::envs::TorcsEnvConfig;
using rcbc::test::LoopbackServer;

namespace {

ScrState onAxis(std::uint64_t tick, double speed_mps) {
  ScrState s;
  s.speed_x_mps = speed_mps;
  s.track_edges_m.fill(50.0);
  s.opponents_m.fill(200.0);
  s.gear = 1;
  s.engine_rpm = 3000.0;
  s.has_tick = true;
  s.tick = tick;
  return s;
}

// Serves one episode: waits for the handshake, sends states[0], then for every further
// state receives one action (recorded) and sends the state. Afterwards it answers one more
// datagram: meta 1 gets ***restart***, anything else `ending` (e.g. ***shutdown***).
void serveEpisode(LoopbackServer& server, const std::vector<ScrState>& states,
                  std::vector<ScrAction>& actions, const std::string& ending = "",
                  double final_wait_s = 2.0) {
  server.identify();
  server.send(formatState(states[0]), true);
  for (std::size_t i = 1; i < states.size(); ++i) {
    auto msg = server.receive();
    ASSERT_TRUE(msg.has_value()) << "no action for state " << i - 1;
    ScrAction a;
    ASSERT_TRUE(parseAction(*msg, a).ok) << *msg;
    actions.push_back(a);
    server.send(formatState(states[i]), true);
  }
  if (auto msg = server.receive(final_wait_s)) {
    ScrAction a;
    ASSERT_TRUE(parseAction(*msg, a).ok) << *msg;
    actions.push_back(a);
    if (a.meta == 1)
      server.send("***restart***", true);
    else if (!ending.empty())
      server.send(ending, true);
  }
}

TorcsEnvConfig configFor(int port) {
  TorcsEnvConfig c;
  c.client.port = port;
  c.client.handshake_timeout_s = 3.0;
  c.client.init_retry_interval_s = 0.05;
  c.step_timeout_s = 2.0;
  c.restart_timeout_s = 2.0;
  return c;
}

}  // namespace

TEST(TorcsEnv, ObservationIsTheDocumentedScaling) {
  LoopbackServer server;
  ScrState s0 = onAxis(1, 25.0);
  s0.angle_rad = 0.5;
  s0.track_edges_m[0] = 100.0;
  s0.track_edges_m[18] = -1.0;
  s0.track_position = -0.4;
  s0.speed_y_mps = -2.5;
  s0.speed_z_mps = 0.5;
  s0.wheel_spin_rad_s = {50.0, 60.0, 70.0, 80.0};
  s0.engine_rpm = 6500.0;
  std::vector<ScrAction> actions;
  std::thread t([&] { serveEpisode(server, {s0}, actions, "", 0.05); });
  TorcsEnv env(configFor(server.port()));
  rcbc::Rng rng(1);
  Step step;
  env.reset(rng, step);
  t.join();
  ASSERT_EQ(step.observation.size(), 29);
  EXPECT_EQ(env.observationSpace().size, 29);
  EXPECT_NEAR(step.observation[0], 0.5 / M_PI, 1e-12);
  EXPECT_NEAR(step.observation[1], 0.5, 1e-12);      // 100 m / 200
  EXPECT_NEAR(step.observation[2], 0.25, 1e-12);     // 50 m / 200
  EXPECT_NEAR(step.observation[19], -0.005, 1e-12);  // -1 (off-track marker) / 200
  EXPECT_NEAR(step.observation[20], -0.4, 1e-12);
  EXPECT_NEAR(step.observation[21], 25.0 / (300 / 3.6), 1e-9);
  EXPECT_NEAR(step.observation[22], -2.5 / (300 / 3.6), 1e-9);
  EXPECT_NEAR(step.observation[23], 0.5 / (300 / 3.6), 1e-9);
  EXPECT_NEAR(step.observation[24], 0.5, 1e-12);
  EXPECT_NEAR(step.observation[27], 0.8, 1e-12);
  EXPECT_NEAR(step.observation[28], 0.65, 1e-12);
  EXPECT_EQ(step.reward, 0.0);
  EXPECT_FALSE(step.done());
  ASSERT_EQ(step.metrics.size(), env.metricNames().size());
  EXPECT_DOUBLE_EQ(step.metrics[0], 25.0);  // speed in m/s
}

TEST(TorcsEnv, ActionIsClampedGearShiftedAndRewardIsGymTorcsInMetresPerSecond) {
  LoopbackServer server;
  ScrState s0 = onAxis(1, 10.0);
  s0.engine_rpm = 5200.0;  // above the 1 -> 2 threshold
  ScrState s1 = onAxis(2, 20.0);
  s1.angle_rad = 0.1;
  s1.track_position = 0.2;
  s1.gear = 2;
  s1.engine_rpm = 2400.0;  // below the 2 -> 1 threshold
  ScrState s2 = s1;
  s2.tick = 3;
  s2.damage = 15.0;  // a collision during this step
  s2.gear = 3;
  s2.engine_rpm = 4000.0;  // no shift
  std::vector<ScrAction> actions;
  std::thread t([&] { serveEpisode(server, {s0, s1, s2}, actions, "", 0.05); });
  TorcsEnv env(configFor(server.port()));
  rcbc::Rng rng(1);
  Step step;
  env.reset(rng, step);
  env.step(Eigen::Vector3d(2.0, 0.7, -0.5), step);  // steering and brake outside the box
  const double expected = 20.0 * std::cos(0.1) - std::fabs(20.0 * std::sin(0.1)) - 20.0 * 0.2;
  EXPECT_NEAR(step.reward, expected, 1e-9);
  EXPECT_FALSE(step.done());
  EXPECT_DOUBLE_EQ(step.metrics[1], 1.0);  // applied steering, clamped
  EXPECT_DOUBLE_EQ(step.metrics[2], 1.0);  // |delta steering| from the centred wheel
  EXPECT_DOUBLE_EQ(step.metrics[3], 0.2);
  env.step(Eigen::Vector3d(0.25, 0.0, 1.0), step);
  EXPECT_EQ(step.reward, -1.0);  // new damage replaces the reward, as gym_torcs
  EXPECT_DOUBLE_EQ(step.metrics[2], 0.75);
  t.join();
  ASSERT_GE(actions.size(), 2u);
  EXPECT_EQ(actions[0].steering, 1.0);
  EXPECT_EQ(actions[0].throttle, 0.7);
  EXPECT_EQ(actions[0].brake, 0.0);
  EXPECT_EQ(actions[0].gear, 2);  // up-shift from s0
  EXPECT_EQ(actions[1].steering, 0.25);
  EXPECT_EQ(actions[1].brake, 1.0);
  // s1 asks for a down-shift, one tick after the up-shift: the gearbox (the bridge's too)
  // waits 10 ticks between shifts.
  EXPECT_EQ(actions[1].gear, 2);
}

TEST(TorcsEnv, NonFiniteOrMisSizedActionThrows) {
  LoopbackServer server;
  std::vector<ScrAction> actions;
  std::thread t([&] { serveEpisode(server, {onAxis(1, 5.0)}, actions, "", 0.05); });
  TorcsEnv env(configFor(server.port()));
  rcbc::Rng rng(1);
  Step step;
  env.reset(rng, step);
  EXPECT_THROW(env.step(Eigen::Vector3d(0.0, std::nan(""), 0.0), step), std::invalid_argument);
  EXPECT_THROW(env.step(Eigen::Vector3d(INFINITY, 0.0, 0.0), step), std::invalid_argument);
  EXPECT_THROW(env.step(Eigen::Vector2d(0.0, 0.0), step), std::invalid_argument);
  t.join();
  EXPECT_TRUE(actions.empty());  // nothing reached the server
}

TEST(TorcsEnv, EpisodeEndsOffTrackBackwardsAndWithoutProgress) {
  struct Case {
    const char* what;
    ScrState last;
    int grace;
  };
  ScrState off = onAxis(2, 20.0);
  off.track_position = 1.05;
  ScrState back = onAxis(2, 20.0);
  back.angle_rad = 2.0;
  ScrState slow = onAxis(2, 1.0);  // 3.6 km/h < 5 km/h
  ScrState fine = onAxis(2, 1.0);
  for (const Case& c : {Case{"off track", off, 500}, Case{"backwards", back, 500},
                        Case{"no progress", slow, 0}, Case{"slow but within the grace steps", fine, 1}}) {
    LoopbackServer server;
    std::vector<ScrAction> actions;
    std::thread t([&] { serveEpisode(server, {onAxis(1, 20.0), c.last}, actions, "", 0.05); });
    TorcsEnvConfig config = configFor(server.port());
    config.no_progress_grace_steps = c.grace;
    TorcsEnv env(config);
    rcbc::Rng rng(1);
    Step step;
    env.reset(rng, step);
    env.step(Eigen::Vector3d(0.0, 0.5, 0.0), step);
    t.join();
    const bool should_end = std::string(c.what) != "slow but within the grace steps";
    EXPECT_EQ(step.terminated, should_end) << c.what;
    EXPECT_FALSE(step.truncated) << c.what;
  }
}

TEST(TorcsEnv, LapLimitAndStepLimitTruncate) {
  {
    LoopbackServer server;
    ScrState s0 = onAxis(1, 30.0);
    s0.current_lap_time_s = 84.2;
    ScrState s1 = onAxis(2, 30.0);
    s1.current_lap_time_s = 0.02;  // the lap clock restarted
    s1.last_lap_time_s = 84.22;
    std::vector<ScrAction> actions;
    std::thread t([&] { serveEpisode(server, {s0, s1}, actions, "", 0.05); });
    TorcsEnv env(configFor(server.port()));
    rcbc::Rng rng(1);
    Step step;
    env.reset(rng, step);
    env.step(Eigen::Vector3d(0.0, 1.0, 0.0), step);
    t.join();
    EXPECT_TRUE(step.truncated);
    EXPECT_FALSE(step.terminated);
    EXPECT_EQ(step.metrics[5], 1.0);    // laps_completed
    EXPECT_EQ(step.metrics[6], 84.22);  // last_lap_time
  }
  {
    LoopbackServer server;
    std::vector<ScrAction> actions;
    std::thread t([&] {
      serveEpisode(server, {onAxis(1, 30.0), onAxis(2, 30.0), onAxis(3, 30.0)}, actions, "", 0.05);
    });
    TorcsEnvConfig config = configFor(server.port());
    config.max_steps = 2;
    TorcsEnv env(config);
    rcbc::Rng rng(1);
    Step step;
    env.reset(rng, step);
    env.step(Eigen::Vector3d(0.0, 1.0, 0.0), step);
    EXPECT_FALSE(step.done());
    env.step(Eigen::Vector3d(0.0, 1.0, 0.0), step);
    EXPECT_TRUE(step.truncated);
    t.join();
  }
}

TEST(TorcsEnv, ResetRestartsWithMetaOneAndRelaunchesAfterShutdown) {
  LoopbackServer server;
  std::vector<ScrAction> actions;
  ScrState off = onAxis(2, 20.0);
  off.track_position = -1.5;
  std::thread t([&] {
    serveEpisode(server, {onAxis(1, 20.0), off}, actions);  // ends with meta 1 -> ***restart***
    serveEpisode(server, {onAxis(1, 0.0), onAxis(2, 3.0)}, actions, "***shutdown***");
  });
  TorcsEnvConfig config = configFor(server.port());
  config.client.handshake_timeout_s = 0.5;
  int relaunches = 0;
  config.relaunch = [&] { ++relaunches; };
  TorcsEnv env(config);
  rcbc::Rng rng(1);
  Step step;
  env.reset(rng, step);
  env.step(Eigen::Vector3d(0.0, 1.0, 0.0), step);
  EXPECT_TRUE(step.terminated);
  env.reset(rng, step);  // meta 1, ***restart***, a new handshake, tick 1 again
  EXPECT_EQ(env.state().tick, 1u);
  EXPECT_EQ(env.stepsInEpisode(), 0);
  env.step(Eigen::Vector3d(0.0, 1.0, 0.0), step);
  EXPECT_FALSE(step.done());
  env.step(Eigen::Vector3d(0.0, 1.0, 0.0), step);  // the server answers ***shutdown***
  EXPECT_TRUE(step.truncated);
  t.join();
  ASSERT_GE(actions.size(), 2u);
  EXPECT_EQ(actions[1].meta, 1);
  EXPECT_EQ(env.client().stats().stale_drops, 0u);
  // The race is over: the next reset needs a relaunch. The callback is called; since this
  // scripted server is gone, the handshake then fails, is relaunched twice more, and ends in a
  // clear error that names the handshake and the tries.
  try {
    env.reset(rng, step);
    ADD_FAILURE() << "reset without a server did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("did not answer"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(3 tries)"), std::string::npos) << e.what();
  }
  EXPECT_EQ(relaunches, 3);
}

TEST(TorcsEnv, ShutdownWithoutRelaunchCallbackIsAClearError) {
  LoopbackServer server;
  std::vector<ScrAction> actions;
  std::thread t([&] { serveEpisode(server, {onAxis(1, 20.0)}, actions, "***shutdown***"); });
  TorcsEnv env(configFor(server.port()));
  rcbc::Rng rng(1);
  Step step;
  env.reset(rng, step);
  env.step(Eigen::Vector3d(0.0, 1.0, 0.0), step);
  t.join();
  EXPECT_TRUE(step.truncated);
  try {
    env.reset(rng, step);
    FAIL() << "reset after ***shutdown*** without a relaunch callback";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("relaunch"), std::string::npos) << e.what();
  }
}
