// ScrClient against a tiny SCR server written here (UDP on loopback only): handshake with a
// lost init, stale ticks, garbage datagrams, actions, restart, shutdown, timeouts.
#include "rcbc/torcs/scr_client.h"

#include "scr_loopback_server.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>

using namespace rcbc::torcs;
using rcbc::test::LoopbackServer;

namespace {

ScrState stateWithTick(std::uint64_t tick, double speed_mps) {
  ScrState s;
  s.speed_x_mps = speed_mps;
  s.track_edges_m.fill(10.0);
  s.opponents_m.fill(200.0);
  s.gear = 2;
  s.has_tick = true;
  s.tick = tick;
  return s;
}

ScrClientConfig fastConfig(int port) {
  ScrClientConfig c;
  c.port = port;
  c.handshake_timeout_s = 3.0;
  c.init_retry_interval_s = 0.05;
  c.receive_timeout_s = 1.0;
  return c;
}

}  // namespace

TEST(ScrClient, HandshakeResendsInitUntilIdentified) {
  LoopbackServer server;
  std::string init_text;
  std::thread t([&] {
    ASSERT_TRUE(server.receive().has_value());  // the first init is "lost": no answer
    init_text = server.identify();
  });
  ScrClient client(fastConfig(server.port()));
  client.connect();
  t.join();
  EXPECT_TRUE(client.connected());
  EXPECT_GE(client.stats().init_attempts, 2u);
  EXPECT_EQ(init_text, formatInit(defaultTrackSensorAngles()));
}

TEST(ScrClient, HandshakeTimesOutWithAClearError) {
  LoopbackServer silent;  // bound but never answers
  ScrClientConfig c = fastConfig(silent.port());
  c.handshake_timeout_s = 0.3;
  ScrClient client(c);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    client.connect();
    FAIL() << "connect() returned without a server answer";
  } catch (const ScrClientError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(silent.port())), std::string::npos) << e.what();
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(elapsed, 2.0);  // bounded: the timeout is honoured, not retried forever
  EXPECT_GE(client.stats().init_attempts, 3u);
  EXPECT_FALSE(client.connected());
}

TEST(ScrClient, NothingListeningIsCountedAsLinkErrorsAndTimesOut) {
  int port = 0;
  {
    LoopbackServer gone;  // take a free port, then close it
    port = gone.port();
  }
  ScrClientConfig c = fastConfig(port);
  c.handshake_timeout_s = 0.3;
  ScrClient client(c);
  EXPECT_THROW(client.connect(), ScrClientError);
  EXPECT_GT(client.stats().link_errors, 0u);
}

TEST(ScrClient, DropsStaleTicksAndGarbageAndCountsThem) {
  LoopbackServer server;
  std::thread t([&] {
    server.identify();
    server.send(formatState(stateWithTick(5, 10.0)), true);
    server.send("(((");                                // garbage that looks like a state
    server.send("hello");                              // neither state nor control word
    server.send(formatState(stateWithTick(5, 11.0)));  // duplicate of tick 5
    server.send(formatState(stateWithTick(3, 12.0)));  // late datagram of an earlier tick
    std::string bad = formatState(stateWithTick(6, 13.0));
    bad.replace(bad.find("(speedX ") + 8, 2, "1.2.3");  // malformed number
    server.send(bad);
    server.send("***identified***");  // duplicate answer: ignored
    server.send(formatState(stateWithTick(7, 14.0)));
  });
  ScrClient client(fastConfig(server.port()));
  client.connect();
  t.join();
  ScrState s;
  ASSERT_EQ(client.receive(s), ScrClient::Event::State);
  EXPECT_EQ(s.tick, 5u);
  EXPECT_DOUBLE_EQ(s.speed_x_mps, 10.0);
  ASSERT_EQ(client.receive(s), ScrClient::Event::State);
  EXPECT_EQ(s.tick, 7u);
  EXPECT_DOUBLE_EQ(s.speed_x_mps, 14.0);
  EXPECT_EQ(client.stats().states, 2u);
  EXPECT_EQ(client.stats().stale_drops, 2u);
  EXPECT_EQ(client.stats().parse_errors, 2u);
  EXPECT_EQ(client.stats().unknown_messages, 1u);
  EXPECT_NE(client.stats().last_parse_error.find("speedX"), std::string::npos)
      << client.stats().last_parse_error;
  // Nothing more comes: a timeout, counted, and the last good state is untouched.
  ASSERT_EQ(client.receive(s, 0.05), ScrClient::Event::Timeout);
  EXPECT_EQ(client.stats().timeouts, 1u);
  EXPECT_EQ(s.tick, 7u);
}

TEST(ScrClient, StatesWithoutTickAreAllTaken) {
  LoopbackServer server;
  std::thread t([&] {
    server.identify();
    ScrState stock = stateWithTick(0, 1.0);
    stock.has_tick = false;
    server.send(formatState(stock));
    server.send(formatState(stock));
  });
  ScrClient client(fastConfig(server.port()));
  client.connect();
  t.join();
  ScrState s;
  EXPECT_EQ(client.receive(s), ScrClient::Event::State);
  EXPECT_EQ(client.receive(s), ScrClient::Event::State);
  EXPECT_FALSE(s.has_tick);
  EXPECT_EQ(client.stats().stale_drops, 0u);
}

TEST(ScrClient, SynchronousActionLoopRestartAndShutdown) {
  LoopbackServer server;
  std::vector<ScrAction> received;
  std::thread t([&] {
    server.identify();
    for (std::uint64_t tick = 1; tick <= 3; ++tick) {
      server.send(formatState(stateWithTick(tick, 1.0 * tick)), true);
      auto msg = server.receive();
      ASSERT_TRUE(msg.has_value());
      ScrAction a;
      ASSERT_TRUE(parseAction(*msg, a).ok) << *msg;
      received.push_back(a);
      if (a.meta == 1) break;
    }
    server.send("***restart***", true);
    server.identify();  // the stock server wants a new handshake after a restart
    server.send(formatState(stateWithTick(1, 0.5)));  // ticks start again from 1
    server.receive();
    server.send("***shutdown***", true);
  });
  ScrClient client(fastConfig(server.port()));
  client.connect();
  ScrState s;
  ASSERT_EQ(client.receive(s), ScrClient::Event::State);
  ScrAction a;
  a.steering = -0.5;
  a.throttle = 0.75;
  a.gear = 3;
  client.sendAction(a);
  ASSERT_EQ(client.receive(s), ScrClient::Event::State);
  EXPECT_EQ(s.tick, 2u);
  ASSERT_TRUE(client.requestRestart(2.0));
  EXPECT_FALSE(client.connected());
  client.connect();
  ASSERT_EQ(client.receive(s), ScrClient::Event::State);
  EXPECT_EQ(s.tick, 1u);  // accepted: the tick history was reset by the new handshake
  client.sendAction(ScrAction{});
  EXPECT_EQ(client.receive(s), ScrClient::Event::Shutdown);
  t.join();
  ASSERT_EQ(received.size(), 2u);
  EXPECT_EQ(received[0].steering, -0.5);
  EXPECT_EQ(received[0].throttle, 0.75);
  EXPECT_EQ(received[0].gear, 3);
  EXPECT_EQ(received[1].meta, 1);
  EXPECT_EQ(client.stats().stale_drops, 0u);
}

TEST(ScrClient, RejectsBadConfigAndBadActions) {
  ScrClientConfig c;
  c.port = 0;
  EXPECT_THROW(ScrClient{c}, std::invalid_argument);
  c.port = 3001;
  c.track_angles_deg[0] = std::nan("");
  EXPECT_THROW(ScrClient{c}, std::invalid_argument);
  LoopbackServer server;
  std::thread t([&] { server.identify(); });
  ScrClient client(fastConfig(server.port()));
  client.connect();
  t.join();
  ScrAction a;
  a.throttle = std::nan("");
  EXPECT_THROW(client.sendAction(a), std::invalid_argument);
  EXPECT_EQ(client.stats().actions_sent, 0u);
  client.close();
  ScrState s;
  EXPECT_THROW(client.receive(s), ScrClientError);
}
