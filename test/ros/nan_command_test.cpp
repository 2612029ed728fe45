// A NaN command is refused (the car brakes instead) and counted in /diagnostics.
#include <atomic>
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

#include "rcbc/ros/expert_driver.h"

namespace {

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

TEST(NanCommand, RefusedAndCountedInDiagnostics) {
  ros::NodeHandle nh;
  rcbc_ros::ExpertControlLaw law{rcbc_ros::ExpertDriverParameters{}};
  std::mutex m;
  double nan_stamp = -1.0;
  int answered_after_nan = 0;
  std::map<double, rcbc::VehicleCommand> applied;  // by stamp
  std::string rejected_count, command_status;
  auto pub = nh.advertise<rcbc::VehicleCommand>("vehicle/command", 10);
  auto state_sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        rcbc::VehicleCommand c = law.compute(*s);
        std::lock_guard<std::mutex> lock(m);
        if (nan_stamp < 0 && s->speed_x > 10.0) {
          c.steering = std::numeric_limits<double>::quiet_NaN();  // the bad one, once
          nan_stamp = s->header.stamp.toSec();
        } else if (nan_stamp >= 0) {
          ++answered_after_nan;
        }
        pub.publish(c);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto applied_sub = nh.subscribe<rcbc::VehicleCommand>(
      "vehicle/applied_command", 100000,
      [&](const rcbc::VehicleCommand::ConstPtr& c) {
        std::lock_guard<std::mutex> lock(m);
        if (nan_stamp >= 0) applied[c->header.stamp.toSec()] = *c;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto diag_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& a) {
        for (const auto& st : a->status) {
          if (!endsWith(st.name, "vehicle/command")) continue;
          for (const auto& kv : st.values)
            if (kv.key == "rejected commands") {
              std::lock_guard<std::mutex> lock(m);
              rejected_count = kv.value;
              command_status = st.message;
            }
        }
      });

  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(45.0);
  auto done = [&] {
    std::lock_guard<std::mutex> lock(m);
    return nan_stamp >= 0 && answered_after_nan > 200 && rejected_count == "1";
  };
  while (!done() && ros::ok() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_GE(nan_stamp, 0.0) << "never reached 10 m/s";
  EXPECT_EQ(rejected_count, "1") << "/diagnostics did not report exactly one rejected command (status: "
                                 << command_status << ")";
  // The tick answered with NaN got the safe action; driving resumed with the next command.
  auto it = applied.find(nan_stamp);
  ASSERT_NE(it, applied.end()) << "no applied command for the tick answered with NaN";
  EXPECT_TRUE(std::isfinite(it->second.steering));
  EXPECT_EQ(it->second.steering, 0.0);
  EXPECT_EQ(it->second.throttle, 0.0);
  EXPECT_EQ(it->second.brake, 1.0);
  auto next = std::next(it);
  ASSERT_NE(next, applied.end());
  EXPECT_GT(next->second.throttle + next->second.brake, 0.0);
  EXPECT_LT(next->second.brake, 1.0) << "driving did not resume after the next valid command";
  for (const auto& [stamp, c] : applied) EXPECT_TRUE(std::isfinite(c.steering)) << "at " << stamp;
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "nan_command_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
