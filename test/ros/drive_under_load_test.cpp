// rostest: the same checkpoint (test/data/torcs_lap_policy.ckpt) driven by `roslaunch rcbc
// drive.launch real_time_factor:=0` twice, the second time with more busy processes than cores:
// the lap time is the same to the millisecond, and the bridge's /diagnostics reports no expired
// wait for an answer. (With the bridge's own 0.02 s wait a loaded machine made the policy act a
// tick late and the lap time varied.)
#include <gtest/gtest.h>
#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>
#include <ros/ros.h>

#include <diagnostic_msgs/DiagnosticArray.h>

#include <csignal>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "node_process.h"
#include "rostest_main.h"

namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::temp_directory_path() / ("rcbc_drive_under_load_" + std::to_string(::getpid()));

struct Drive {
  double lap_time = 0.0;                // s, simulated: last_lap_time once the first lap is done
  long long waits_expired = -1;         // the bridge's latest /diagnostics value
  long long waits_expired_at_lap = -1;  // ... once the lap was done, before the launch was stopped
  double last_stamp = 0.0;              // s, simulated: the latest state seen
  double first_expired_by = -1.0;       // s, simulated: latest state when an expired wait was first reported
  std::string output;
};

// One drive.launch until its first lap is done (2 laps, so the first one's time is in many
// states), then stopped.
Drive drive(const std::string& name, const std::string& real_time_factor) {
  ros::NodeHandle nh;
  Drive d;
  std::mutex m;
  auto diagnostics_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& a) {
        std::lock_guard<std::mutex> lock(m);
        for (const auto& status : a->status)
          for (const auto& kv : status.values)
            if (kv.key == "waits expired") {
              d.waits_expired = std::stoll(kv.value);
              if (d.waits_expired > 0 && d.first_expired_by < 0) d.first_expired_by = d.last_stamp;
            }
      });
  const std::string policy = std::string(RCBC_SOURCE_DIR) + "/test/data/torcs_lap_policy.ckpt";
  NodeProcess launch("roslaunch",
                     {"rcbc", "drive.launch", "policy:=" + policy, "laps:=2", "port:=0",
                      "real_time_factor:=" + real_time_factor, "respawn:=false"},
                     (kDir / (name + ".log")).string());
  // The states are subscribed once the race runs: the bridge starts it at the first subscriber of
  // the states (drive.launch: wait_for_subscribers 1), which must be the driver, not this test.
  // The actions it applies (not counted as subscribers of the states) say that it started.
  bool started = false;
  ros::Subscriber applied_sub = nh.subscribe<rcbc::VehicleCommand>(
      "vehicle/applied_command", 10, [&](const rcbc::VehicleCommand::ConstPtr&) {
        std::lock_guard<std::mutex> lock(m);
        started = true;
      });
  auto raceStarted = [&] {
    std::lock_guard<std::mutex> lock(m);
    return started;
  };
  const ros::WallTime start_by = ros::WallTime::now() + ros::WallDuration(60);
  while (!raceStarted() && launch.running() && ros::WallTime::now() < start_by)
    ros::WallDuration(0.01).sleep();
  ros::Subscriber state_sub =
      nh.subscribe<rcbc::VehicleState>("vehicle/state", 1000, [&](const rcbc::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        if (d.lap_time == 0.0 && s->last_lap_time > 0.0) d.lap_time = s->last_lap_time;
        d.last_stamp = s->header.stamp.toSec();
      });
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(200);
  auto lapped = [&] {
    std::lock_guard<std::mutex> lock(m);
    return d.lap_time > 0.0;
  };
  while (!lapped() && launch.running() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  ros::WallDuration(1.5).sleep();  // one more /diagnostics period
  {
    std::lock_guard<std::mutex> lock(m);
    d.waits_expired_at_lap = d.waits_expired;  // the stop leaves states unanswered: not counted
  }
  launch.signalGroup(SIGINT);
  EXPECT_TRUE(launch.waitExit(30).has_value()) << name << ": drive.launch did not stop";
  state_sub.shutdown();
  applied_sub.shutdown();
  diagnostics_sub.shutdown();
  std::lock_guard<std::mutex> lock(m);
  d.output = launch.output();
  return d;
}

TEST(DriveUnderLoad, SameLapTimeWithTheCpuBusy) {
  fs::create_directories(kDir);
  const Drive quiet = drive("quiet", "10");
  ASSERT_GT(quiet.lap_time, 100.0) << quiet.output;  // the fixture laps in ~126.6 s

  // A busy process per core, at the drive's own priority, for the whole second drive (twice as
  // many also starved the rostests that scripts/test runs alongside).
  std::vector<std::unique_ptr<NodeProcess>> burners;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  for (unsigned i = 0; i < cores; ++i)
    burners.push_back(
        std::make_unique<NodeProcess>("sh", std::vector<std::string>{"-c", "while :; do :; done"},
                                      (kDir / ("burner" + std::to_string(i) + ".log")).string()));
  const Drive busy = drive("busy", "10");
  burners.clear();  // killed

  EXPECT_EQ(busy.lap_time, quiet.lap_time) << "quiet:\n" << quiet.output << "\nbusy:\n" << busy.output;
  EXPECT_EQ(quiet.waits_expired_at_lap, 0)
      << "first reported by simulated time " << quiet.first_expired_by << " s\n"
      << quiet.output;
  EXPECT_EQ(busy.waits_expired_at_lap, 0)
      << "first reported by simulated time " << busy.first_expired_by << " s\n"
      << busy.output;
  fs::remove_all(kDir);
}

}  // namespace

int main(int argc, char** argv) { return runRostests(argc, argv, "drive_under_load_test", 2); }
