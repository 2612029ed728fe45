// Soak run of the TORCS bridge (the ROS half of test/bench/soak.cpp): many short races through
// torcs_bridge_node, each ended by ~restart (SCR meta 1), and a kill -9 of the bridge's torcs-bin
// every `kill_every` races (the bridge then relaunches TORCS). This node drives with the expert's
// control law. Checks and prints:
//   - the bridge's resident memory at the end within 10 % of its value after race 50;
//   - no hang (no vehicle/state for 30 s is a failure);
//   - exactly one torcs-bin child of the bridge throughout, the bridge's file descriptors the
//     same at the end as after race 50; after the bridge is stopped (SIGINT): no torcs-bin left
//     and the SCR port free.
// Not a test (not in CI): a benchmark program. Start the bridge first, without respawn:
//
//   roslaunch rcbc torcs.launch port:=3391 laps:=1000 respawn:=false use_sim_time:=false &
//   rosrun rcbc ros_soak_bridge [races = 1000] [ticks per race = 300] [kill_every = 25] [port = 3391]
//
// Exit status 0 when every check holds, 1 otherwise; the bridge is stopped at the end.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

#include "proc_scan.h"
#include "rcbc/common/loopback_port.h"
#include "rcbc/ros/expert_driver.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "ros_soak_bridge", ros::init_options::AnonymousName);
  const int races = argc > 1 ? std::atoi(argv[1]) : 1000;
  const int ticks = argc > 2 ? std::atoi(argv[2]) : 300;
  const int kill_every = argc > 3 ? std::atoi(argv[3]) : 25;
  const int port = argc > 4 ? std::atoi(argv[4]) : 3391;
  if (races < 60 || ticks < 20 || kill_every < 0) {
    std::fprintf(stderr,
                 "usage: ros_soak_bridge [races >= 60] [ticks per race >= 20] [kill_every >= 0] [port]\n");
    return 2;
  }
  ros::NodeHandle nh;
  rcbc_ros::ExpertControlLaw law{rcbc_ros::ExpertDriverParameters{}};
  std::mutex m;
  int torcs_pid = -1;
  std::string deaths, relaunches, restarts;
  std::uint64_t last_tick = 0;
  long long states = 0, race_states = 0;
  int new_races = 0;
  ros::WallTime last_state = ros::WallTime::now();
  auto pub = nh.advertise<rcbc::VehicleCommand>("vehicle/command", 100);
  auto state_sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 1000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        pub.publish(law.compute(*s));
        std::lock_guard<std::mutex> lock(m);
        if (states > 0 && s->tick < last_tick) {
          ++new_races;
          race_states = 0;
        }
        last_tick = s->tick;
        ++states;
        ++race_states;
        last_state = ros::WallTime::now();
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto diag_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& a) {
        for (const auto& st : a->status)
          for (const auto& kv : st.values) {
            std::lock_guard<std::mutex> lock(m);
            if (kv.key == "TORCS pid") torcs_pid = std::atoi(kv.value.c_str());
            if (kv.key == "TORCS deaths") deaths = kv.value;
            if (kv.key == "relaunches") relaunches = kv.value;
            if (kv.key == "restarts") restarts = kv.value;
          }
      });
  ros::AsyncSpinner spinner(2);
  spinner.start();

  std::printf(
      "ros_soak_bridge: waiting for the bridge (roslaunch rcbc torcs.launch port:=%d laps:=1000 "
      "respawn:=false "
      "use_sim_time:=false)...\n",
      port);
  std::fflush(stdout);
  int bridge_pid = -1;
  const ros::WallTime find_by = ros::WallTime::now() + ros::WallDuration(60.0);
  while (ros::ok() && ros::WallTime::now() < find_by && bridge_pid < 0) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (torcs_pid > 0 && states > 0)
        for (const auto& [pid, ppid] : processes("torcs-bin"))
          if (pid == torcs_pid) bridge_pid = ppid;
    }
    ros::WallDuration(0.1).sleep();
  }
  if (bridge_pid < 0) {
    std::fprintf(stderr, "ros_soak_bridge: no bridge with a TORCS pid on /diagnostics and vehicle/state\n");
    return 2;
  }
  std::printf("bridge pid %d, TORCS pid %d: %d races of %d ticks, kill -9 every %d\n", bridge_pid, torcs_pid,
              races, ticks, kill_every);
  std::fflush(stdout);

  const ros::WallTime t0 = ros::WallTime::now();
  ros::ServiceClient restart = nh.serviceClient<std_srvs::Trigger>("/torcs_bridge/restart");
  long rss_50 = -1, rss_max = 0;
  int fds_50 = -1, kills = 0, failed_restarts = 0, children_wrong = 0, race = 0;
  double slowest_restart = 0.0;
  bool hang = false;
  // Waits until pred() holds; false when states stopped for 30 s (a hang) or ROS shut down.
  auto waitFor = [&](auto&& pred) {
    while (ros::ok()) {
      {
        std::lock_guard<std::mutex> lock(m);
        if (pred()) return true;
        if ((ros::WallTime::now() - last_state).toSec() > 30.0) return false;
      }
      ros::WallDuration(0.002).sleep();
    }
    return false;
  };
  while (ros::ok() && race < races) {
    const bool kill_this = kill_every > 0 && (race + 1) % kill_every == 0;
    const int races_before = [&] {
      std::lock_guard<std::mutex> lock(m);
      return new_races;
    }();
    // Drive until the race is long enough (or, for a kill, half way).
    const int wanted = kill_this ? ticks / 2 : ticks;
    if (!waitFor([&] { return race_states >= wanted; })) {
      hang = ros::ok();
      break;
    }
    const auto children = childrenNamed("torcs-bin", bridge_pid);
    if (children.size() != 1) ++children_wrong;
    const ros::WallTime r0 = ros::WallTime::now();
    if (kill_this && !children.empty()) {
      ::kill(children[0], SIGKILL);
      ++kills;
    } else {
      std_srvs::Trigger srv;
      if (!restart.call(srv) || !srv.response.success) ++failed_restarts;
    }
    // The next race has started when the ticks count from the start again.
    if (!waitFor([&] { return new_races > races_before; })) {
      hang = ros::ok();
      break;
    }
    slowest_restart = std::max(slowest_restart, (ros::WallTime::now() - r0).toSec());
    ++race;
    const long rss = statusKb(std::to_string(bridge_pid), "VmRSS");
    rss_max = std::max(rss_max, rss);
    if (race == 50) {
      rss_50 = rss;
      fds_50 = countFds(std::to_string(bridge_pid));
    }
    if (race % 100 == 0) {
      std::printf("  race %d: bridge RSS %ld kB, %d fds, %zu torcs-bin, %.0f s\n", race, rss,
                  countFds(std::to_string(bridge_pid)), childrenNamed("torcs-bin", bridge_pid).size(),
                  (ros::WallTime::now() - t0).toSec());
      std::fflush(stdout);
    }
  }
  const double wall = (ros::WallTime::now() - t0).toSec();
  const long rss_end = statusKb(std::to_string(bridge_pid), "VmRSS");
  const int fds_end = countFds(std::to_string(bridge_pid));
  ros::WallDuration(1.2).sleep();  // one more /diagnostics report
  long long total_states = 0;
  std::string diag_deaths, diag_relaunches, diag_restarts;
  {
    std::lock_guard<std::mutex> lock(m);
    total_states = states;
    diag_deaths = deaths;
    diag_relaunches = relaunches;
    diag_restarts = restarts;
  }

  // Stop the bridge as roslaunch would (SIGINT) and look for leftovers.
  const auto last_children = childrenNamed("torcs-bin", bridge_pid);
  ::kill(bridge_pid, SIGINT);
  const ros::WallTime stop_by = ros::WallTime::now() + ros::WallDuration(15.0);
  while (::kill(bridge_pid, 0) == 0 && ros::WallTime::now() < stop_by) ros::WallDuration(0.05).sleep();
  const bool bridge_gone = ::kill(bridge_pid, 0) != 0;
  ros::WallDuration(0.5).sleep();
  int left = 0;
  for (int pid : last_children)
    if (::kill(pid, 0) == 0) ++left;
  const bool port_free = rcbc::loopbackPortFree(port, SOCK_DGRAM);
  const double growth = rss_50 > 0 ? 100.0 * (rss_end - rss_50) / rss_50 : 0.0;

  std::printf(
      "races %d (%d restarts via ~restart, %d kill -9 of torcs-bin), %lld states, wall %.1f s (%.0f "
      "states/s)\n",
      race, race - kills, kills, total_states, wall, total_states / wall);
  std::printf(
      "bridge /diagnostics: restarts %s, TORCS deaths %s, relaunches %s; failed ~restart calls %d; slowest "
      "race change %.2f s\n",
      diag_restarts.c_str(), diag_deaths.c_str(), diag_relaunches.c_str(), failed_restarts, slowest_restart);
  std::printf("bridge resident memory: %ld kB after race 50, %ld kB at the end (%+.1f %%), max %ld kB\n",
              rss_50, rss_end, growth, rss_max);
  std::printf(
      "bridge file descriptors: %d after race 50, %d at the end; torcs-bin children != 1 at %d checks\n",
      fds_50, fds_end, children_wrong);
  std::printf("after SIGINT: bridge exited %s, torcs-bin left %d, UDP port %d free %s\n",
              bridge_gone ? "yes" : "no", left, port, port_free ? "yes" : "no");
  bool ok = true;
  auto check = [&](bool holds, const char* what) {
    std::printf("  %s: %s\n", holds ? "ok  " : "FAIL", what);
    ok = ok && holds;
  };
  check(!hang, "no hang (a state at least every 30 s)");
  check(race >= races, "all races ran");
  check(rss_50 > 0 && growth <= 10.0,
        "bridge resident memory at the end within 10 % of the value after race 50");
  check(failed_restarts == 0, "every ~restart succeeded");
  check(diag_deaths == std::to_string(kills), "every kill counted as a TORCS death on /diagnostics");
  check(fds_end == fds_50, "no file descriptor leaked");
  check(children_wrong == 0, "exactly one torcs-bin child throughout");
  check(bridge_gone && left == 0 && port_free, "bridge stopped, no torcs-bin left, port free");
  std::printf("ros_soak_bridge: %s\n", ok ? "PASSED" : "FAILED");
  return ok ? 0 : 1;
}
