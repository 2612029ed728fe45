// torcs_server: TORCS 1.3.7 in console mode with rcbc's rcbc_scr robot, for any SCR client
// (snakeoil, gym_torcs, the championship's C++/Java clients, your own). It builds the
// overlay dirs and race files (TorcsLauncher), prints the UDP port(s), restarts the race as
// often as asked, and stops every TORCS it started on Ctrl-C. docs/torcs_server.md.
//
//   rosrun rcbc torcs_server [--port 3001] [--track g-track-1] [--laps 3] [--mode timed|sync]
//                            [--instances N] [--episodes N] ...   (--help lists them all)
#include <CLI/CLI.hpp>

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "rcbc/torcs/torcs_launcher.h"

namespace {

volatile sig_atomic_t g_stop_signal = 0;

void onStopSignal(int sig) { g_stop_signal = sig; }

struct Instance {
  std::unique_ptr<rcbc::torcs::TorcsLauncher> torcs;
  int races_started = 0;
  bool finished = false;
};

}  // namespace

int main(int argc, char** argv) {
  rcbc::torcs::TorcsLaunchOptions o;
  o.laps = 3;
  o.synchronous = false;
  std::string mode = "timed", actions = "stock";
  int instances = 1, episodes = 1;
  CLI::App app{
      "TORCS 1.3.7 (console mode: no display, faster than real time in sync mode) with the rcbc_scr robot, "
      "for any SCR client. Instance i listens on UDP port PORT + i; each runs EPISODES races (a client's "
      "(meta 1) restarts a race inside it). Ctrl-C stops every TORCS started here.",
      "torcs_server"};
  app.add_option("--port", o.base_port, "UDP port of the first instance (SCR: 3001)")
      ->capture_default_str()
      ->check(CLI::Range(1024, 65535));
  app.add_option("--track", o.track_name, "track name, a directory under tracks/CATEGORY/ of torcs-data")
      ->capture_default_str();
  app.add_option("--category", o.track_category, "track category: road, oval or dirt")->capture_default_str();
  app.add_option("--laps", o.laps, "laps per race")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--mode", mode,
                 "timed: the stock server's semantics (each tick waits up to 10 ms of real time for the "
                 "action, then reuses the last one); sync: TORCS waits for every action, so a race is "
                 "reproducible and runs as fast as the client answers")
      ->capture_default_str()
      ->check(CLI::IsMember({"timed", "sync"}));
  app.add_option("--instances", instances, "TORCS processes, one car each, on consecutive ports")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--episodes", episodes,
                 "races per instance: when a race ends (laps done, or the client gone) TORCS starts it "
                 "again, this many times in all; 0: for ever")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  app.add_option("--actions", actions,
                 "stock: values clamped to their ranges, unknown keys ignored, a focus outside +-90 means "
                 "no focus reading (each kind logged once); strict: any of these brakes the car for that "
                 "tick. NaN, inf and unparsable actions always brake")
      ->capture_default_str()
      ->check(CLI::IsMember({"stock", "strict"}));
  app.add_option("--client-timeout", o.client_timeout_s,
                 "sync mode: seconds without an action before TORCS carries on in timed mode (until a "
                 "client identifies again)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--client-gone", o.client_gone_s,
                 "seconds without a datagram from the client before the race ends (TORCS exits and frees "
                 "the port); 0: never")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--bind", o.bind_address, "IPv4 address to listen on (0.0.0.0: every interface)")
      ->capture_default_str();
  app.add_option("--car", o.car_model, "car model (SCR's reference car: car1-trb1)")->capture_default_str();
  app.add_flag("--keep-run-dirs", o.keep_run_dir,
               "keep each instance's run dir (race.xml, torcs.log) at exit");
  // roslaunch appends __name:=... and __log:=...: not ours.
  std::vector<std::string> args;
  for (int i = argc - 1; i >= 1; --i)
    if (std::strstr(argv[i], ":=") == nullptr) args.emplace_back(argv[i]);
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  o.synchronous = mode == "sync";
  o.strict_actions = actions == "strict";
  o.cars = 1;

  std::vector<Instance> all(static_cast<std::size_t>(instances));
  try {
    for (int i = 0; i < instances; ++i) {
      rcbc::torcs::TorcsLaunchOptions oi = o;
      oi.base_port = o.base_port + i;
      oi.validate();
      all[static_cast<std::size_t>(i)].torcs = std::make_unique<rcbc::torcs::TorcsLauncher>(oi);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "torcs_server: %s\n", e.what());
    return 2;
  }

  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGHUP, &sa, nullptr);

  std::printf(
      "torcs_server: TORCS 1.3.7, console mode, robot rcbc_scr, car %s, track %s/%s, %d lap%s, %s mode%s, "
      "%s actions, %s\n",
      o.car_model.c_str(), o.track_category.c_str(), o.track_name.c_str(), o.laps, o.laps == 1 ? "" : "s",
      mode.c_str(),
      o.synchronous ? " (reproducible: TORCS waits for every action)" : " (stock: 10 ms a tick)",
      actions.c_str(),
      episodes == 0 ? "races for ever" : (std::to_string(episodes) + " race(s) per instance").c_str());
  if (o.synchronous)
    std::printf("torcs_server: a client silent for %g s is served in timed mode until it identifies again\n",
                o.client_timeout_s);
  if (o.client_gone_s > 0)
    std::printf("torcs_server: a client silent for %g s ends its race\n", o.client_gone_s);
  auto startRace = [&](int i) {
    Instance& in = all[static_cast<std::size_t>(i)];
    in.torcs->start();
    ++in.races_started;
    std::printf("torcs_server: instance %d: SCR server on UDP %s:%d (race %d%s, torcs-bin pid %d, log %s)\n",
                i, o.bind_address.c_str(), in.torcs->port(0), in.races_started,
                episodes ? (" of " + std::to_string(episodes)).c_str() : "",
                static_cast<int>(in.torcs->pid()), in.torcs->logPath().c_str());
  };
  int status = 0;
  try {
    for (int i = 0; i < instances; ++i) startRace(i);
    std::printf("torcs_server: waiting for SCR clients (SCR(init ...) on the port(s) above); Ctrl-C stops\n");
    std::fflush(stdout);
    int left = instances;
    while (left > 0 && !g_stop_signal) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      for (int i = 0; i < instances && !g_stop_signal; ++i) {
        Instance& in = all[static_cast<std::size_t>(i)];
        if (in.finished || in.torcs->isRunning()) continue;
        const rcbc::torcs::TorcsExit e = in.torcs->lastExit();
        std::printf("torcs_server: instance %d: race %d over, torcs-bin %s\n", i, in.races_started,
                    rcbc::torcs::toString(e).c_str());
        if (!e.exited || e.code != 0) std::printf("%s\n", in.torcs->logTail(800).c_str());
        if (episodes == 0 || in.races_started < episodes) {
          startRace(i);
        } else {
          in.finished = true;
          --left;
        }
        std::fflush(stdout);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "torcs_server: %s\n", e.what());
    status = 1;
  }
  int stopped = 0;
  for (Instance& in : all) {
    if (in.torcs && in.torcs->isRunning()) {
      in.torcs->stop();
      ++stopped;
    }
  }
  if (g_stop_signal)
    std::printf("torcs_server: %s: stopped %d TORCS process%s\n", ::strsignal(g_stop_signal), stopped,
                stopped == 1 ? "" : "es");
  else if (status == 0)
    std::printf("torcs_server: every race done\n");
  return status;
}
