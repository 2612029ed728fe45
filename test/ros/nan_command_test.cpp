// Bad commands never reach the car: NaN and +/-inf fields are refused (the car brakes for that
// tick with the wheel centred) and counted in /diagnostics; finite values out of range are
// clamped into range and counted. Driving resumes with the next valid command.
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <string>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

#include "diagnostic_status_subscription.h"
#include "rcbc/ros/expert_driver.h"

namespace {

// The bad commands, by the number of states after the first one at 10 m/s.
enum Bad { kNanSteering, kInfThrottle, kMinusInfBrake, kOutOfRange, kNumBad };
constexpr int kSpacing = 50;  // states between two bad commands

TEST(NanCommand, NonFiniteRefusedOutOfRangeClampedAllCounted) {
  ros::NodeHandle nh;
  rcbc_ros::ExpertControlLaw law{rcbc_ros::ExpertDriverParameters{}};
  const double inf = std::numeric_limits<double>::infinity();
  std::mutex m;
  int since_fast = -1;  // states since the car first reached 10 m/s
  double bad_stamp[kNumBad] = {-1, -1, -1, -1};
  std::map<double, rcbc::VehicleCommand> applied;  // by stamp
  std::string rejected_count, clamped_count, last_clamp, command_status;
  auto pub = nh.advertise<rcbc::VehicleCommand>("vehicle/command", 10);
  auto state_sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        rcbc::VehicleCommand c = law.compute(*s);
        std::lock_guard<std::mutex> lock(m);
        if (since_fast < 0 && s->speed_x > 10.0) since_fast = 0;
        if (since_fast >= 0 && since_fast % kSpacing == 0 && since_fast / kSpacing < kNumBad) {
          const int bad = since_fast / kSpacing;
          bad_stamp[bad] = s->header.stamp.toSec();
          switch (bad) {
            case kNanSteering:
              c.steering = std::numeric_limits<double>::quiet_NaN();
              break;
            case kInfThrottle:
              c.throttle = inf;
              break;
            case kMinusInfBrake:
              c.brake = -inf;
              break;
            case kOutOfRange:
              c.steering = 2.5;
              c.throttle = 1.7;
              c.brake = -0.3;
              break;
          }
        }
        if (since_fast >= 0) ++since_fast;
        pub.publish(c);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto applied_sub = nh.subscribe<rcbc::VehicleCommand>(
      "vehicle/applied_command", 100000,
      [&](const rcbc::VehicleCommand::ConstPtr& c) {
        // Every tick is kept: with two spinner threads an applied command can be handled before
        // the state callback that marked its tick as bad.
        std::lock_guard<std::mutex> lock(m);
        applied[c->header.stamp.toSec()] = *c;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto diag_sub =
      subscribeDiagnosticStatus(nh, "vehicle/command", [&](const diagnostic_msgs::DiagnosticStatus& st) {
        std::lock_guard<std::mutex> lock(m);
        command_status = st.message;
        for (const auto& kv : st.values) {
          if (kv.key == "rejected commands") rejected_count = kv.value;
          if (kv.key == "clamped commands") clamped_count = kv.value;
          if (kv.key == "last clamp") last_clamp = kv.value;
        }
      });

  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(45.0);
  auto done = [&] {
    std::lock_guard<std::mutex> lock(m);
    return since_fast > kNumBad * kSpacing + 200 && rejected_count == "3" && !clamped_count.empty() &&
           std::stoi(clamped_count) >= 1;
  };
  while (!done() && ros::ok() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_GE(bad_stamp[kNanSteering], 0.0) << "never reached 10 m/s";
  ASSERT_GE(bad_stamp[kOutOfRange], 0.0) << "not all bad commands were sent";
  EXPECT_EQ(rejected_count, "3") << "/diagnostics did not report exactly three rejected commands (status: "
                                 << command_status << ")";
  ASSERT_FALSE(clamped_count.empty());
  EXPECT_GE(std::stoi(clamped_count), 1) << "the out-of-range command was not counted as clamped";
  std::printf("rejected %s, clamped %s (last clamp: %s)\n", rejected_count.c_str(), clamped_count.c_str(),
              last_clamp.c_str());
  // Each tick answered with a non-finite command got the safe action; driving resumed with the
  // next command.
  for (int bad : {kNanSteering, kInfThrottle, kMinusInfBrake}) {
    auto it = applied.find(bad_stamp[bad]);
    ASSERT_NE(it, applied.end()) << "no applied command for the tick of bad command " << bad;
    EXPECT_EQ(it->second.steering, 0.0) << "bad command " << bad;
    EXPECT_EQ(it->second.throttle, 0.0) << "bad command " << bad;
    EXPECT_EQ(it->second.brake, 1.0) << "bad command " << bad;
    auto next = std::next(it);
    ASSERT_NE(next, applied.end());
    EXPECT_GT(next->second.throttle + next->second.brake, 0.0);
    EXPECT_LT(next->second.brake, 1.0) << "driving did not resume after bad command " << bad;
  }
  // The out-of-range one reached the car clamped: full left lock, full throttle, no brake.
  auto it = applied.find(bad_stamp[kOutOfRange]);
  ASSERT_NE(it, applied.end()) << "no applied command for the tick of the out-of-range command";
  EXPECT_EQ(it->second.steering, 1.0);
  EXPECT_EQ(it->second.throttle, 1.0);
  EXPECT_EQ(it->second.brake, 0.0);
  for (const auto& [stamp, c] : applied) {
    EXPECT_TRUE(std::isfinite(c.steering) && std::isfinite(c.throttle) && std::isfinite(c.brake))
        << "at " << stamp;
    EXPECT_TRUE(c.steering >= -1.0 && c.steering <= 1.0 && c.throttle >= 0.0 && c.throttle <= 1.0 &&
                c.brake >= 0.0 && c.brake <= 1.0)
        << "out of range at " << stamp;
  }
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "nan_command_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
