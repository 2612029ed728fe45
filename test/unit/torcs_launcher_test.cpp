// TorcsLauncher with the real TORCS 1.3.7 in console mode and rcbc's rcbc_scr module: the
// SCR handshake, states (parsed strictly by ScrCodec), ticks in synchronous mode, restart,
// a NaN action, kill -9 and relaunch, two instances at once, race end, clear errors.
// The client side is a bare UDP socket here, so these tests check the server on its own.
#include "rcbc/torcs/torcs_launcher.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "rcbc/torcs/scr_codec.h"
#include "torcs_test_support.h"

namespace {

using rcbc::torcs::ScrState;
using rcbc::torcs::TorcsLauncher;
using rcbc::torcs::TorcsLaunchError;
using rcbc::torcs::TorcsLaunchOptions;

// A bare SCR client socket.
class UdpPeer {
 public:
  explicit UdpPeer(int port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    server_.sin_family = AF_INET;
    server_.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &server_.sin_addr);
  }
  ~UdpPeer() { ::close(fd_); }
  void send(const std::string& s) {
    ::sendto(fd_, s.data(), s.size(), 0, reinterpret_cast<sockaddr*>(&server_), sizeof server_);
  }
  std::optional<std::string> receive(double timeout_s) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout_s * 1000)) <= 0) return std::nullopt;
    char buf[4096];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n < 0) return std::nullopt;
    return std::string(buf, static_cast<std::size_t>(n));
  }
  // Sends the init until ***identified*** comes back (TORCS may still be loading).
  bool identify(double timeout_s = 20.0) {
    const std::string init = rcbc::torcs::formatInit(rcbc::torcs::defaultTrackSensorAngles());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      send(init);
      if (auto r = receive(0.1); r && r->rfind("***identified***", 0) == 0) return true;
    }
    return false;
  }
  // The next state; fails the test on anything else.
  ScrState state(double timeout_s = 10.0) {
    auto r = receive(timeout_s);
    EXPECT_TRUE(r.has_value()) << "no state within " << timeout_s << " s";
    if (!r) return {};
    ScrState s;
    const auto st = rcbc::torcs::parseState(*r, s);
    EXPECT_TRUE(st.ok) << st.message << " at " << st.offset << " in: " << *r;
    EXPECT_EQ(r->back(), '\0') << "datagram not NUL-terminated";
    EXPECT_LT(r->size(), 1000u);
    return s;
  }
  std::string raw(double timeout_s = 10.0) { return receive(timeout_s).value_or(""); }

 private:
  int fd_ = -1;
  sockaddr_in server_{};
};

std::string drive(double throttle, double brake, double steer, int gear = 1) {
  std::ostringstream ss;
  ss << "(accel " << throttle << ")(brake " << brake << ")(gear " << gear << ")(steer " << steer
     << ")(clutch 0)(focus 0)(meta 0)";
  return ss.str();
}

// A calm lane keeper: enough to finish a lap.
std::string keepLane(const ScrState& s, double target_kmh = 70) {
  const double steer = std::clamp((s.angle_rad - 0.5 * s.track_position) / 0.366519, -1.0, 1.0);
  const double kmh = s.speed_x_mps * 3.6;
  return drive(kmh < target_kmh ? 0.6 : 0.0, 0.0, steer, 1);
}

using rcbc::torcs::test::freeOptions;
using rcbc::torcs::test::haveTorcs;
using rcbc::torcs::test::readAll;

TEST(TorcsLauncher, HandshakeStatesAndOneTickPerActionInSyncMode) {
  REQUIRE_TORCS();
  TorcsLauncher torcs(freeOptions());
  torcs.start();
  EXPECT_TRUE(torcs.isRunning());
  UdpPeer peer(torcs.port(0));
  ASSERT_TRUE(peer.identify()) << torcs.logTail();

  ScrState s = peer.state();
  ASSERT_TRUE(s.has_tick);
  ASSERT_TRUE(s.has_pose);
  EXPECT_EQ(s.tick, 1u);
  EXPECT_LE(std::fabs(s.track_position), 1.0);
  for (double t : s.track_edges_m) {
    EXPECT_GE(t, 0.0);
    EXPECT_LE(t, 200.0);
  }
  for (double o : s.opponents_m) EXPECT_EQ(o, 200.0);  // alone on the track
  // The range finders at -90 and +90 degrees span the track's width (car inside it).
  const double width = s.track_edges_m.front() + s.track_edges_m.back();
  EXPECT_NEAR(s.track_edges_m.front() - s.track_edges_m.back(), -s.track_position * width, 0.3);

  // Synchronous: without an answer, TORCS does not move on.
  EXPECT_FALSE(peer.receive(0.2).has_value());

  const double x0 = s.pose_x_m, y0 = s.pose_y_m;
  std::uint64_t tick = s.tick;
  double max_speed = 0;
  for (int i = 0; i < 400; ++i) {
    peer.send(keepLane(s));
    s = peer.state();
    ASSERT_EQ(s.tick, tick + 1) << "one state per action";
    tick = s.tick;
    max_speed = std::max(max_speed, s.speed_x_mps);
  }
  // 400 ticks = 8 s of simulated time, 2 s of them before the start signal.
  EXPECT_GT(max_speed, 5.0);
  EXPECT_GT(s.distance_raced_m, 20.0);
  EXPECT_GT(std::hypot(s.pose_x_m - x0, s.pose_y_m - y0), 20.0);
  EXPECT_GT(s.current_lap_time_s, 0.0);
  EXPECT_EQ(s.race_position, 1);
  EXPECT_GT(s.engine_rpm, 0.0);
  torcs.stop();
  EXPECT_FALSE(torcs.isRunning());
}

TEST(TorcsLauncher, MetaRestartStartsTheSameRaceAgain) {
  REQUIRE_TORCS();
  TorcsLauncher torcs(freeOptions());
  torcs.start();
  UdpPeer peer(torcs.port(0));
  double x0 = 0, y0 = 0;
  for (int episode = 0; episode < 3; ++episode) {
    ASSERT_TRUE(peer.identify()) << "episode " << episode << "\n" << torcs.logTail();
    ScrState s = peer.state();
    EXPECT_EQ(s.tick, 1u) << "ticks count from the (re)start";
    if (episode == 0) {
      x0 = s.pose_x_m;
      y0 = s.pose_y_m;
    }
    EXPECT_NEAR(s.pose_x_m, x0, 1e-3) << "back on the grid";
    EXPECT_NEAR(s.pose_y_m, y0, 1e-3);
    // The second episode restarts during the countdown (the first 100 ticks).
    const int steps = episode == 1 ? 20 : 200;
    for (int i = 0; i < steps; ++i) {
      peer.send(keepLane(s));
      s = peer.state();
    }
    if (episode != 1) {
      EXPECT_GT(std::hypot(s.pose_x_m - x0, s.pose_y_m - y0), 1.0);
    }
    peer.send("(meta 1)");
    EXPECT_EQ(peer.raw().rfind("***restart***", 0), 0u);
  }
  EXPECT_TRUE(torcs.isRunning()) << "a restart stays in the same process";
  EXPECT_EQ(torcs.launches(), 1);
}

TEST(TorcsLauncher, StrictActionsNonFiniteAndOutOfRangeBrakeAndAreCounted) {
  REQUIRE_TORCS();
  TorcsLaunchOptions o = freeOptions();
  o.strict_actions = true;
  TorcsLauncher torcs(o);
  torcs.start();
  UdpPeer peer(torcs.port(0));
  ASSERT_TRUE(peer.identify());
  ScrState s = peer.state();
  for (int i = 0; i < 500; ++i) {  // to speed
    peer.send(keepLane(s, 80));
    s = peer.state();
  }
  const double fast = s.speed_x_mps;
  ASSERT_GT(fast, 10.0);
  const std::string bad[] = {"(accel nan)(brake 0)(gear 1)(steer 0)",
                             "(accel 1)(steer inf)",
                             "(accel 1)(steer 7)",
                             "(accel 1)(gear 42)",
                             "(accel 1)(brake -0.5)",
                             "garbage",
                             std::string(3000, '(')};
  std::uint64_t tick = s.tick;
  for (int i = 0; i < 100; ++i) {
    peer.send(bad[i % 7]);
    s = peer.state();
    ASSERT_EQ(s.tick, ++tick) << "a bad action is answered like any other";
  }
  // 2 s of the safe action (full brake): the car has slowed down a lot.
  EXPECT_LT(s.speed_x_mps, 0.5 * fast);
  for (int i = 0; i < 50; ++i) {  // and it still drives
    peer.send(drive(1.0, 0.0, 0.0));
    s = peer.state();
  }
  EXPECT_TRUE(torcs.isRunning());
  torcs.stop();
  const std::string log = readAll(torcs.logPath());
  EXPECT_NE(log.find("action rejected"), std::string::npos) << log;
}

TEST(TorcsLauncher, KillNineIsNoticedAndRelaunchWorks) {
  REQUIRE_TORCS();
  TorcsLauncher torcs(freeOptions());
  torcs.start();
  UdpPeer peer(torcs.port(0));
  ASSERT_TRUE(peer.identify());
  peer.state();
  const pid_t first = torcs.pid();
  ASSERT_EQ(::kill(first, SIGKILL), 0);
  ASSERT_TRUE(torcs.waitForExit(5.0));
  EXPECT_FALSE(torcs.isRunning());
  EXPECT_TRUE(torcs.lastExit().signaled);
  EXPECT_EQ(torcs.lastExit().signal, SIGKILL);

  torcs.relaunch();
  EXPECT_TRUE(torcs.isRunning());
  EXPECT_NE(torcs.pid(), first);
  EXPECT_EQ(torcs.launches(), 2);
  ASSERT_TRUE(peer.identify()) << torcs.logTail();
  const ScrState s = peer.state();
  EXPECT_EQ(s.tick, 1u);
}

TEST(TorcsLauncher, TwoInstancesRunAtOnceOnDistinctPorts) {
  REQUIRE_TORCS();
  TorcsLaunchOptions a = freeOptions(), b = freeOptions();
  if (b.base_port == a.base_port) b.base_port = a.base_port + 10;
  b.track_name = "e-track-2";  // a different track, to tell them apart
  TorcsLauncher ta(a), tb(b);
  ta.start();
  tb.start();
  EXPECT_NE(ta.runDir(), tb.runDir());
  UdpPeer pa(ta.port(0)), pb(tb.port(0));
  ASSERT_TRUE(pa.identify());
  ASSERT_TRUE(pb.identify());
  ScrState sa = pa.state(), sb = pb.state();
  EXPECT_GT(std::hypot(sa.pose_x_m - sb.pose_x_m, sa.pose_y_m - sb.pose_y_m), 1.0) << "two tracks";
  for (int i = 0; i < 300; ++i) {
    pa.send(keepLane(sa));
    pb.send(keepLane(sb));
    sa = pa.state();
    sb = pb.state();
  }
  EXPECT_EQ(sa.tick, 301u);
  EXPECT_EQ(sb.tick, 301u);
  EXPECT_TRUE(ta.isRunning());
  EXPECT_TRUE(tb.isRunning());
}

TEST(TorcsLauncher, TwoCarsInOneRaceSeeEachOther) {
  REQUIRE_TORCS();
  TorcsLaunchOptions o = freeOptions();
  o.cars = 2;
  TorcsLauncher torcs(o);
  torcs.start();
  UdpPeer p0(torcs.port(0)), p1(torcs.port(1));
  // The race starts once both cars have a client, whatever the order: the second car's
  // client starts first and keeps retrying until the first car's has identified too.
  bool second = false;
  std::thread t([&] { second = p1.identify(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const bool first = p0.identify();
  t.join();
  ASSERT_TRUE(first);
  ASSERT_TRUE(second);
  // TORCS drives its cars in turn: in sync mode car 1's state comes after car 0's action.
  ScrState s0 = p0.state();
  p0.send(drive(0, 1, 0));
  ScrState s1 = p1.state(1.0);
  const double d = std::hypot(s0.pose_x_m - s1.pose_x_m, s0.pose_y_m - s1.pose_y_m);
  ASSERT_LT(d, 200.0);
  double nearest = 200;
  for (double v : s0.opponents_m) nearest = std::min(nearest, v);
  EXPECT_NEAR(nearest, d, 0.01) << "the other car, centre to centre";
  EXPECT_NE(s0.race_position, s1.race_position);
}

TEST(TorcsLauncher, StockRobotsRaceAsOpponents) {
  REQUIRE_TORCS();
  TorcsLaunchOptions o = freeOptions();
  o.opponents = {{"bt", 0}};
  TorcsLauncher torcs(o);
  torcs.start();
  UdpPeer peer(torcs.port(0));
  ASSERT_TRUE(peer.identify()) << torcs.logTail();
  ScrState s = peer.state();
  double nearest = 200;
  for (double v : s.opponents_m) nearest = std::min(nearest, v);
  EXPECT_LT(nearest, 50.0) << "bt is on the grid next to us";
  // We stand still; bt drives off and leads.
  for (int i = 0; i < 400; ++i) {
    peer.send(drive(0, 1, 0));
    s = peer.state();
  }
  EXPECT_EQ(s.race_position, 2);
}

TEST(TorcsLauncher, InheritedModuleOverridesAreIgnored) {
  REQUIRE_TORCS();
  TorcsLaunchOptions o = freeOptions();
  ::setenv("RCBC_SCR_BASE_PORT", std::to_string(o.base_port + 5).c_str(), 1);
  ::setenv("RCBC_SCR_MODE", "timed", 1);
  TorcsLauncher torcs(o);
  torcs.start();
  ::unsetenv("RCBC_SCR_BASE_PORT");
  ::unsetenv("RCBC_SCR_MODE");
  UdpPeer peer(torcs.port(0));
  ASSERT_TRUE(peer.identify()) << "the launcher's port, not the environment's\n" << torcs.logTail();
  peer.state();
  EXPECT_FALSE(peer.receive(0.2).has_value()) << "still synchronous";
}

TEST(TorcsLauncher, TimedModeDoesNotWait) {
  REQUIRE_TORCS();
  TorcsLaunchOptions o = freeOptions();
  o.synchronous = false;
  TorcsLauncher torcs(o);
  torcs.start();
  UdpPeer peer(torcs.port(0));
  ASSERT_TRUE(peer.identify());
  // Silent client: the stock 10 ms timeout per tick, so states keep coming.
  int states = 0;
  std::uint64_t last = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(400);
  while (std::chrono::steady_clock::now() < until)
    if (auto r = peer.receive(0.1)) {
      ScrState s;
      ASSERT_TRUE(rcbc::torcs::parseState(*r, s).ok);
      EXPECT_GT(s.tick, last);
      last = s.tick;
      ++states;
    }
  EXPECT_GE(states, 10);
}

TEST(TorcsLauncher, RaceEndSendsShutdownAndTorcsExits) {
  REQUIRE_TORCS();
  TorcsLaunchOptions o = freeOptions();
  o.laps = 1;
  TorcsLauncher torcs(o);
  torcs.start();
  UdpPeer peer(torcs.port(0));
  ASSERT_TRUE(peer.identify());
  ScrState s = peer.state();
  std::string last;
  // Range finders along a whole lap, curves included: with the car along the track axis
  // the -90 and +90 degree rays are normal to both edges (radial in a curve), so they
  // measure the distances to the edges that trackPos implies.
  int checked = 0;
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {  // one lap of g-track-1 (2 km) takes about 5000 ticks
    peer.send(keepLane(s, 90));
    last = peer.raw();
    if (last.rfind("***", 0) == 0) break;
    ASSERT_TRUE(rcbc::torcs::parseState(last, s).ok) << last;
    const double left = s.track_edges_m.front(), right = s.track_edges_m.back();
    if (std::fabs(s.angle_rad) < 0.01 && std::fabs(s.track_position) < 0.9) {
      worst = std::max(worst, std::fabs((left - right) + s.track_position * (left + right)));
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
  EXPECT_LT(worst, 0.05) << "metres, over " << checked << " ticks";
  EXPECT_EQ(last.rfind("***shutdown***", 0), 0u)
      << "after " << s.tick << " ticks, lap time " << s.last_lap_time_s;
  EXPECT_GT(s.last_lap_time_s, 0.0);
  ASSERT_TRUE(torcs.waitForExit(10.0));
  EXPECT_TRUE(torcs.lastExit().exited);
}

// Range finders against trackPos (see RaceEndSendsShutdownAndTorcsExits) on other tracks:
// an oval (long banked arcs) and a road course with varying width.
TEST(TorcsLauncher, RangeFindersAgreeWithTrackPosOnOtherTracks) {
  REQUIRE_TORCS();
  for (const auto& [category, name] : {std::pair<std::string, std::string>{"oval", "a-speedway"},
                                       std::pair<std::string, std::string>{"road", "e-track-2"}}) {
    TorcsLaunchOptions o = freeOptions();
    o.track_category = category;
    o.track_name = name;
    TorcsLauncher torcs(o);
    torcs.start();
    UdpPeer peer(torcs.port(0));
    ASSERT_TRUE(peer.identify()) << name;
    ScrState s = peer.state();
    int checked = 0;
    double worst = 0;
    for (int i = 0; i < 3000; ++i) {
      peer.send(keepLane(s, 70));
      s = peer.state();
      const double left = s.track_edges_m.front(), right = s.track_edges_m.back();
      if (std::fabs(s.angle_rad) < 0.01 && std::fabs(s.track_position) < 0.9 && left > 0 && right > 0) {
        worst = std::max(worst, std::fabs((left - right) + s.track_position * (left + right)));
        ++checked;
      }
    }
    EXPECT_GT(checked, 300) << name;
    EXPECT_LT(worst, 0.05) << name << ": metres, over " << checked << " ticks";
  }
}

TEST(TorcsLauncher, SilentClientIsServedInTimedModeUntilItIdentifiesAgainThenTheRaceEnds) {
  REQUIRE_TORCS();
  TorcsLaunchOptions o = freeOptions();
  o.client_timeout_s = 0.2;
  o.client_gone_s = 1.0;
  TorcsLauncher torcs(o);
  torcs.start();
  UdpPeer peer(torcs.port(0));
  ASSERT_TRUE(peer.identify());
  // Silent for 0.6 s: after 0.2 s the stock timed mode, 10 ms a tick.
  int states = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(600);
  while (std::chrono::steady_clock::now() < until)
    if (peer.receive(0.1)) ++states;
  EXPECT_GE(states, 12) << "timed mode after the client timeout";
  // Identifying again takes over: synchronous again, one state per action.
  ASSERT_TRUE(peer.identify());
  while (peer.receive(0.05)) {
  }
  peer.send(drive(0.5, 0.0, 0.0));
  ScrState s = peer.state();
  peer.send(drive(0.5, 0.0, 0.0));
  EXPECT_EQ(peer.state().tick, s.tick + 1);
  EXPECT_FALSE(peer.receive(0.03).has_value()) << "synchronous again: TORCS waits for the action";
  // Then silent for good: served in timed mode, and after 1 s without a datagram the race ends.
  std::string last;
  const auto quiet = std::chrono::steady_clock::now();
  for (int i = 0; i < 100000; ++i) {
    last = peer.raw(5.0);
    if (last.empty() || last.rfind("***", 0) == 0) break;
  }
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - quiet).count();
  EXPECT_EQ(last.rfind("***shutdown***", 0), 0u) << last;
  EXPECT_GT(took, 0.9);
  EXPECT_LT(took, 3.0);
  ASSERT_TRUE(torcs.waitForExit(10.0)) << "torcs-bin ends instead of holding its port";
  EXPECT_TRUE(torcs.lastExit().exited);
  const std::string log = readAll(torcs.logPath());
  EXPECT_NE(log.find("continuing in timed mode"), std::string::npos) << log;
  EXPECT_NE(log.find("it takes over, back to sync mode"), std::string::npos) << log;
}

// "Gone" for a pid: no such process, or a zombie nobody has reaped yet.
bool processGone(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return true;
  std::string line;
  std::getline(stat, line);
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';
}

TEST(TorcsLauncher, TorcsDoesNotOutliveACrashedOwner) {
  REQUIRE_TORCS();
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  // The owner never cleans up: give it a run dir this test removes.
  TorcsLaunchOptions options = freeOptions();
  options.run_dir =
      (std::filesystem::temp_directory_path() / ("rcbc-torcs-owner-" + std::to_string(::getpid()))).string();
  const pid_t owner = ::fork();
  ASSERT_GE(owner, 0);
  if (owner == 0) {
    // The owner starts TORCS and dies without running any destructor.
    ::close(fds[0]);
    pid_t torcs_pid = -1;
    try {
      auto* torcs = new TorcsLauncher(options);
      torcs->start();
      torcs_pid = torcs->pid();
    } catch (...) {
    }
    (void)!::write(fds[1], &torcs_pid, sizeof torcs_pid);
    ::_exit(0);
  }
  ::close(fds[1]);
  pid_t torcs_pid = -1;
  ASSERT_EQ(::read(fds[0], &torcs_pid, sizeof torcs_pid), static_cast<ssize_t>(sizeof torcs_pid));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(owner, &status, 0);
  ASSERT_GT(torcs_pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!processGone(torcs_pid) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const bool gone = processGone(torcs_pid);
  if (!gone) ::kill(torcs_pid, SIGKILL);  // do not leave it behind either way
  std::filesystem::remove_all(options.run_dir);
  EXPECT_TRUE(gone) << "torcs-bin " << torcs_pid << " outlived its launcher's process";
}

TEST(TorcsLauncher, ClearErrors) {
  TorcsLaunchOptions o = freeOptions();
  o.track_name = "no-such-track";
  if (haveTorcs()) {
    try {
      TorcsLauncher(o).start();
      ADD_FAILURE() << "a missing track was accepted";
    } catch (const TorcsLaunchError& e) {
      EXPECT_NE(std::string(e.what()).find("no-such-track"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("g-track-1"), std::string::npos)
          << "lists the tracks: " << e.what();
    }
  }
  o = freeOptions();
  o.torcs_lib_dir = "/nonexistent/torcs";
  try {
    TorcsLauncher(o).start();
    ADD_FAILURE() << "a missing torcs-bin was accepted";
  } catch (const TorcsLaunchError& e) {
    EXPECT_NE(std::string(e.what()).find("torcs-bin"), std::string::npos) << e.what();
  }
  o = freeOptions();
  o.module_dir = "/nonexistent/module";
  if (haveTorcs()) {
    try {
      TorcsLauncher(o).start();
      ADD_FAILURE() << "a missing module was accepted";
    } catch (const TorcsLaunchError& e) {
      EXPECT_NE(std::string(e.what()).find("rcbc_scr.so"), std::string::npos) << e.what();
    }
  }
  if (haveTorcs()) {
    o = freeOptions();
    o.graphics = true;
    const char* display = std::getenv("DISPLAY");
    const std::string saved = display ? display : "";
    ::unsetenv("DISPLAY");
    try {
      TorcsLauncher(o).start();
      ADD_FAILURE() << "graphics without a display was accepted";
    } catch (const TorcsLaunchError& e) {
      EXPECT_NE(std::string(e.what()).find("DISPLAY"), std::string::npos) << e.what();
    }
    if (display) ::setenv("DISPLAY", saved.c_str(), 1);
  }
  o = freeOptions();
  o.opponents = {{"no_such_robot", 0}};
  if (haveTorcs()) {
    try {
      TorcsLauncher(o).start();
      ADD_FAILURE() << "a missing opponent module was accepted";
    } catch (const TorcsLaunchError& e) {
      EXPECT_NE(std::string(e.what()).find("no_such_robot"), std::string::npos) << e.what();
    }
  }
  o = freeOptions();
  o.cars = 11;
  EXPECT_THROW(TorcsLauncher{o}, TorcsLaunchError);
  o = freeOptions();
  o.track_name = "../etc";
  EXPECT_THROW(TorcsLauncher{o}, TorcsLaunchError);
}

TEST(TorcsLauncher, BusyPortIsReported) {
  REQUIRE_TORCS();
  TorcsLaunchOptions o = freeOptions();
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(o.base_port));
  inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  TorcsLauncher torcs(o);
  try {
    torcs.start();
    ADD_FAILURE() << "a busy port was accepted";
  } catch (const TorcsLaunchError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(o.base_port)), std::string::npos) << e.what();
  }
  ::close(fd);
  EXPECT_FALSE(torcs.isRunning());
}

}  // namespace
