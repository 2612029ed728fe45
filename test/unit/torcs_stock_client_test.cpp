// The real TORCS 1.3.7 (console mode, rcbc_scr) with a stock SCR client in a separate
// process (test/scripts/stock_scr_client.py): it sends `focus 360`, an accel above 1 and a
// key of its own, as existing clients do, and the car must drive; a client that quits
// mid-race must not hold TORCS and its port.
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rcbc/common/loopback_port.h"
#include "rcbc/torcs/torcs_launcher.h"
#include "torcs_test_support.h"

namespace {

using rcbc::torcs::TorcsLauncher;
using rcbc::torcs::TorcsLaunchOptions;

using rcbc::torcs::test::readAll;

TorcsLaunchOptions freeOptions() { return rcbc::torcs::test::freeOptions(24000); }

struct ClientRun {
  std::vector<double> speeds_mps;  // by tick
  std::vector<double> focus;       // the first focus sensor, by tick
  std::string output;
  int status = -1;
};

// Runs the stock client to its end (race end, or `ticks` states).
ClientRun runStockClient(int port, int ticks, const std::string& extra = "") {
  const std::string cmd = "/usr/bin/python3 " RCBC_SOURCE_DIR "/test/scripts/stock_scr_client.py --port " +
                          std::to_string(port) + " --ticks " + std::to_string(ticks) + " " + extra + " 2>&1";
  ClientRun run;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) {
    ADD_FAILURE() << "cannot start " << cmd;
    return run;
  }
  char line[512];
  while (std::fgets(line, sizeof line, p)) {
    run.output += line;
    int tick = 0;
    double speed = 0.0, focus = 0.0;
    if (std::sscanf(line, "tick %d speed_mps %lf focus %lf", &tick, &speed, &focus) == 3) {
      run.speeds_mps.push_back(speed);
      run.focus.push_back(focus);
    }
  }
  run.status = ::pclose(p);
  return run;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

double maxOf(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, x);
  return m;
}

}  // namespace

TEST(TorcsStockClient, Focus360OutOfRangeAccelAndUnknownKeyStillDrive) {
  REQUIRE_TORCS();
  TorcsLauncher torcs(freeOptions());  // sync mode, stock-compatible actions (the defaults)
  torcs.start();
  const ClientRun run = runStockClient(torcs.port(0), 200);
  ASSERT_EQ(run.status, 0) << run.output;
  ASSERT_EQ(run.speeds_mps.size(), 200u) << run.output;
  EXPECT_GT(maxOf(run.speeds_mps), 10.0) << "the car drives forward within 200 ticks:\n" << run.output;
  EXPECT_EQ(run.focus.back(), -1.0) << "focus 360 means no focus reading";
  torcs.stop();
  const std::string log = readAll(torcs.logPath());
  // Each kind logged once, with its value; nothing braked.
  EXPECT_EQ(count(log, "focus outside [-90, 90]: no focus reading (360"), 1u) << log;
  EXPECT_EQ(count(log, "accel outside [0, 1]: clamped (1.3"), 1u) << log;
  EXPECT_EQ(count(log, "unknown key: ignored (nitro"), 1u) << log;
  EXPECT_EQ(count(log, "action rejected"), 0u) << log;
}

TEST(TorcsStockClient, StrictActionsBrakeTheSameClient) {
  REQUIRE_TORCS();
  TorcsLaunchOptions o = freeOptions();
  o.strict_actions = true;
  TorcsLauncher torcs(o);
  torcs.start();
  const ClientRun run = runStockClient(torcs.port(0), 200);
  ASSERT_EQ(run.status, 0) << run.output;
  ASSERT_EQ(run.speeds_mps.size(), 200u) << run.output;
  EXPECT_LT(maxOf(run.speeds_mps), 1.0) << "every action is replaced by the safe one:\n" << run.output;
  torcs.stop();
  const std::string log = readAll(torcs.logPath());
  EXPECT_NE(log.find("action rejected (action 'accel' value 1.3"), std::string::npos) << log;
}

TEST(TorcsStockClient, ClientThatQuitsMidRaceFreesTorcsAndItsPortWithinAMinute) {
  REQUIRE_TORCS();
  TorcsLauncher torcs(freeOptions());  // sync mode, client timeout 1 s, gone after 30 s
  torcs.start();
  const ClientRun run = runStockClient(torcs.port(0), 100);  // then it closes its socket
  ASSERT_EQ(run.status, 0) << run.output;
  ASSERT_EQ(run.speeds_mps.size(), 100u) << run.output;
  const auto quit = std::chrono::steady_clock::now();
  ASSERT_TRUE(torcs.waitForExit(60.0)) << "torcs-bin still runs 60 s after its client quit:\n"
                                       << torcs.logTail();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - quit).count();
  EXPECT_TRUE(torcs.lastExit().exited && torcs.lastExit().code == 0) << torcs.logTail();
  EXPECT_TRUE(rcbc::loopbackPortFree(torcs.port(0), SOCK_DGRAM)) << "UDP port " << torcs.port(0);
  EXPECT_GT(took, 29.0) << "the race ends after the client was silent for 30 s, not before";
  const std::string log = readAll(torcs.logPath());
  EXPECT_NE(log.find("continuing in timed mode"), std::string::npos) << log;
  EXPECT_NE(log.find("it is gone, ending the race"), std::string::npos) << log;
  std::printf("torcs-bin exited %.1f s after its client quit\n", took);
}
