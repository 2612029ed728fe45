// A second driver publishes on vehicle/command while the expert drives: the bridge brakes for
// as long as both are heard (neither driver's command reaches the car), reports the conflict
// on /diagnostics naming both publishers, and follows the expert again once the second one has
// been silent for command_timeout of simulated time and 0.5 s of wall time.
#include <map>
#include <mutex>
#include <string>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

#include "diagnostic_status_subscription.h"
#include "wait_until.h"

namespace {

bool safe(const rcbc::VehicleCommand& c) { return c.brake == 1.0 && c.throttle == 0.0 && c.steering == 0.0; }

TEST(FaultTwoPublishers, BridgeBrakesReportsBothAndFollowsTheOneLeft) {
  ros::NodeHandle nh;
  double timeout = 0.0;
  ASSERT_TRUE(nh.getParam("torcs_bridge/command_timeout", timeout));
  // The second driver answers at least this many states over at least 2 s of wall time (two
  // /diagnostics periods, whatever the simulation speed).
  constexpr int kConflictStates = 300;
  ros::WallTime second_started;
  bool second_done = false;
  std::mutex m;
  double max_speed = 0.0;
  double first_second = -1.0, last_second = -1.0;  // stamps the second driver answered
  int answered = 0;
  std::map<double, rcbc::VehicleCommand> applied;  // by stamp
  std::map<double, ros::WallTime> applied_wall;    // when it arrived here
  std::string error_message, conflicting;
  std::string command_level_after;
  int command_level = -1;
  auto pub = nh.advertise<rcbc::VehicleCommand>("vehicle/command", 100);
  auto state_sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        max_speed = std::max(max_speed, s->speed_x);
        if (max_speed < 12.0 || second_done) return;
        if (answered >= kConflictStates && (ros::WallTime::now() - second_started).toSec() > 2.0) {
          second_done = true;
          return;
        }
        // The second driver: hard left at full throttle, stamped like a driver answering.
        rcbc::VehicleCommand c;
        c.header.stamp = s->header.stamp;
        c.steering = 0.6;
        c.throttle = 0.9;
        pub.publish(c);
        if (answered++ == 0) {
          first_second = s->header.stamp.toSec();
          second_started = ros::WallTime::now();
        }
        last_second = s->header.stamp.toSec();
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto applied_sub = nh.subscribe<rcbc::VehicleCommand>(
      "vehicle/applied_command", 100000,
      [&](const rcbc::VehicleCommand::ConstPtr& c) {
        std::lock_guard<std::mutex> lock(m);
        applied[c->header.stamp.toSec()] = *c;
        applied_wall[c->header.stamp.toSec()] = ros::WallTime::now();
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto diag_sub =
      subscribeDiagnosticStatus(nh, "vehicle/command", [&](const diagnostic_msgs::DiagnosticStatus& st) {
        std::lock_guard<std::mutex> lock(m);
        command_level = st.level;
        if (st.level == diagnostic_msgs::DiagnosticStatus::ERROR && error_message.empty()) {
          error_message = st.message;
          for (const auto& kv : st.values)
            if (kv.key == "conflicting publishers") conflicting = kv.value;
        }
      });
  auto wait = [&](double seconds, auto&& pred) { return waitLocked(m, seconds, pred); };
  // The conflict, then 2 s of wall time and 3 s of simulated time with the expert alone.
  ASSERT_TRUE(wait(60.0, [&] { return second_done; }))
      << "the expert never reached 12 m/s (max " << max_speed << ")";
  ros::WallDuration(2.0).sleep();  // also one more /diagnostics period
  ASSERT_TRUE(wait(30.0, [&] { return applied.rbegin()->first > last_second + 3.0; })) << "states stopped";
  std::lock_guard<std::mutex> lock(m);

  EXPECT_NE(error_message.find("more than one publisher"), std::string::npos) << error_message;
  EXPECT_NE(conflicting.find("/expert_driver"), std::string::npos) << conflicting;
  EXPECT_NE(conflicting.find(ros::this_node::getName()), std::string::npos) << conflicting;
  EXPECT_EQ(command_level, diagnostic_msgs::DiagnosticStatus::OK) << "the conflict did not clear";

  int braked = 0, second_applied = 0, followed = 0;
  double resumed = -1.0, conflict_start = -1.0;
  // The bridge knows of the conflict once the second driver's first command arrives, a few
  // ticks after the state it answers at hundreds of times real time: the first braked action.
  for (const auto& [stamp, c] : applied)
    if (stamp > first_second && safe(c)) {
      conflict_start = stamp;
      break;
    }
  ASSERT_GT(conflict_start, 0.0) << "the bridge never braked for the conflict";
  // In wall time: from the second driver's first command to this node seeing the braked action.
  const double notice_wall_s = (applied_wall[conflict_start] - second_started).toSec();
  EXPECT_LT(notice_wall_s, 0.5) << "the conflict was noticed late";
  for (const auto& [stamp, c] : applied) {
    if (c.steering == 0.6 && c.throttle == 0.9) ++second_applied;
    // From then until command_timeout after the second driver's last command (the bridge may
    // brake longer: it also waits 0.5 s of wall time).
    if (stamp >= conflict_start && stamp <= last_second + timeout + 1e-6) {
      EXPECT_TRUE(safe(c)) << "at " << stamp << " during the conflict: steering " << c.steering
                           << " throttle " << c.throttle << " brake " << c.brake;
      ++braked;
    }
    if (stamp > last_second + timeout + 0.02 + 1e-6 && !safe(c)) {
      if (resumed < 0) resumed = stamp - last_second;
      ++followed;
    }
  }
  std::printf(
      "conflict over %.2f s (simulated), braking from %.2f s (simulated; %.3f s wall) after the second "
      "driver's first command: %d actions braked; the expert drove again %.2f s after the second "
      "driver's last command (command_timeout %.2f s, and 0.5 s of wall time); error: '%s' (%s)\n",
      last_second - first_second, conflict_start - first_second, notice_wall_s, braked, resumed, timeout,
      error_message.c_str(), conflicting.c_str());
  EXPECT_EQ(second_applied, 0) << "the second driver's commands reached the car";
  EXPECT_GE(braked, kConflictStates - 5);
  EXPECT_GT(followed, 100) << "the bridge did not follow the expert again";
  EXPECT_GT(resumed, timeout - 1e-6);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fault_two_publishers_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
